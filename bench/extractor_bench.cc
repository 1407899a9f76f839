// Google Benchmark: stripe extraction speed on a 480-column x 640-row frame, one core.
// Prints frames/s for every extractor.

#include <benchmark/benchmark.h>

#include <cmath>

#include "image_proc/stripe_extractor.h"

namespace {

using namespace povscan::image_proc;

cv::Mat Frame() {
  cv::Mat img(640, 480, CV_32FC1, cv::Scalar(0));
  for (int u = 0; u < img.cols; ++u) {
    const double c = 300 + 40 * std::sin(u / 60.0);
    for (int v = 0; v < img.rows; ++v)
      img.at<float>(v, u) = 0.7f * std::exp(-(v - c) * (v - c) / 4.5);
  }
  return img;
}

void BM_Extract(benchmark::State& state) {
  const cv::Mat img = Frame();
  ExtractorParams p;
  p.method = static_cast<ExtractorMethod>(state.range(0));
  for (auto _ : state) benchmark::DoNotOptimize(ExtractStripe(img, p));
  state.SetLabel(MethodName(p.method));
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Extract)->DenseRange(0, 6)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
