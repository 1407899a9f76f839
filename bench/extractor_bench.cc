// Google Benchmark: stripe extraction speed on a 480-column x 640-row frame, one core.
// Prints frames/s for every extractor, and the example plug-in's (the cost of a plug-in call).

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

// The example plug-in (examples/plugins/wcog.c, a copy of `cog`) on the same frame, over all 640
// rows (range 0) and over a 128-row window of interest (range 1): against BM_Extract/1, the cost
// of the plug-in call (copy of the band into shared memory, two messages, the checks).
void BM_Plugin(benchmark::State& state) {
  const cv::Mat img = Frame();
  ExtractorParams p;
  p.method = ExtractorMethod::kPlugin;
  p.plugin = POVSCAN_WCOG_PLUGIN;
  const int first = state.range(0) ? 236 : 0, last = state.range(0) ? 363 : 639;
  for (auto _ : state) benchmark::DoNotOptimize(ExtractStripe(img, p, first, last));
  state.SetLabel(state.range(0) ? "plugin:wcog, 128 rows" : "plugin:wcog, 640 rows");
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Plugin)->DenseRange(0, 1)->Unit(benchmark::kMicrosecond);

// The built-in cog over the same 128-row window, for BM_Plugin/1.
void BM_CogBand(benchmark::State& state) {
  const cv::Mat img = Frame();
  ExtractorParams p;
  p.method = ExtractorMethod::kCentreOfGravity;
  for (auto _ : state) benchmark::DoNotOptimize(ExtractStripe(img, p, 236, 363));
  state.SetLabel("cog, 128 rows");
}
BENCHMARK(BM_CogBand)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
