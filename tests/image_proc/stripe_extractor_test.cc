#include "image_proc/stripe_extractor.h"

#include <cmath>
#include <random>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::image_proc {
namespace {

// A stripe of Gaussian sigma `s` (px) centred at `c`, peak about `a`, sampled over n pixels.
// area=true integrates over each pixel [k-0.5, k+0.5] (a real sensor); false samples pixel centres.
std::vector<float> Stripe(int n, double c, double s, double a, bool area) {
  std::vector<float> x(n);
  for (int k = 0; k < n; ++k) {
    if (area) {
      const double r = std::sqrt(2.0) * s;
      x[k] = static_cast<float>(a * s * std::sqrt(M_PI / 2) *
                                (std::erf((k + 0.5 - c) / r) - std::erf((k - 0.5 - c) / r)));
    } else {
      x[k] = static_cast<float>(a * std::exp(-(k - c) * (k - c) / (2 * s * s)));
    }
  }
  return x;
}

struct Case {
  ExtractorMethod method;
  bool area;
  double sigma;
  double max_err_px;  // the bound this method meets on noise-free stripes of this kind
};

class ExtractorAccuracy : public ::testing::TestWithParam<Case> {};

TEST_P(ExtractorAccuracy, NoiseFreeStripeWithKnownCentre) {
  const Case c = GetParam();
  ExtractorParams p;
  p.method = c.method;
  double worst = 0;
  for (int i = 0; i <= 40; ++i) {
    const double centre = 30 + i / 40.0;  // every subpixel phase
    const auto line = Stripe(64, centre, c.sigma, 0.8, c.area);
    const StripeSample s = ExtractLine(line.data(), 64, 0, 63, p);
    ASSERT_TRUE(s.valid) << MethodName(c.method) << " at " << centre;
    worst = std::max(worst, std::abs(s.v - centre));
  }
  EXPECT_LE(worst, c.max_err_px) << MethodName(c.method) << " sigma " << c.sigma
                                 << (c.area ? " area" : " point");
  RecordProperty("worst_error_px", std::to_string(worst));
}

INSTANTIATE_TEST_SUITE_P(
    AllMethods,
    ExtractorAccuracy,
    ::testing::Values(
        // A point-sampled Gaussian is exactly what the log-parabola models; an area-sampled one
        // is very nearly Gaussian.
        Case{ExtractorMethod::kGaussian3, false, 1.5, 1e-5},
        Case{ExtractorMethod::kGaussian3, true, 1.5, 1e-3},
        Case{ExtractorMethod::kGaussian3, true, 1.0, 1e-3},
        // The threshold that makes centre of gravity robust to noise clips the tails unevenly:
        // a phase-dependent error that shrinks as the stripe widens.
        Case{ExtractorMethod::kCentreOfGravity, false, 1.5, 0.02},
        Case{ExtractorMethod::kCentreOfGravity, true, 1.5, 0.02},
        Case{ExtractorMethod::kCentreOfGravity, true, 2.5, 0.01},
        // Linear interpolation of the half-maximum crossings errs where the profile is curved.
        Case{ExtractorMethod::kOGorman, true, 1.0, 0.03},
        Case{ExtractorMethod::kOGorman, false, 1.5, 0.015},
        Case{ExtractorMethod::kOGorman, true, 1.5, 0.015},
        Case{ExtractorMethod::kOGorman, true, 2.5, 0.005},
        // No subpixel step at all.
        Case{ExtractorMethod::kPeak, true, 1.5, 0.5 + 1e-9},
        // A parabola is the wrong model for a Gaussian: a phase-dependent bias.
        Case{ExtractorMethod::kParabola, true, 1.5, 0.025},
        Case{ExtractorMethod::kParabola, true, 2.5, 0.01},
        Case{ExtractorMethod::kBlaisRioux, true, 1.5, 0.015},
        Case{ExtractorMethod::kBlaisRioux, true, 2.5, 0.008},
        // Steger's offset comes from a Taylor expansion at the peak pixel.
        Case{ExtractorMethod::kSteger, true, 1.5, 0.04},
        Case{ExtractorMethod::kSteger, true, 2.5, 0.02}),
    [](const ::testing::TestParamInfo<Case>& info) {
      const Case& c = info.param;
      return MethodName(c.method) + (c.area ? "_area_" : "_point_") + "sigma" +
             std::to_string(static_cast<int>(c.sigma * 10));
    });

TEST(StripeExtractorTest, NoisyStripeStaysClose) {
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0, 0.01);
  for (auto m : {ExtractorMethod::kCentreOfGravity,
                 ExtractorMethod::kGaussian3,
                 ExtractorMethod::kOGorman}) {
    ExtractorParams p;
    p.method = m;
    double sum_sq = 0;
    int n = 0;
    for (int i = 0; i < 200; ++i) {
      const double centre = 20 + 0.013 * i;
      auto line = Stripe(48, centre, 1.6, 0.7, true);
      for (auto& v : line) v = static_cast<float>(std::max(0.0, v + noise(rng)));
      const StripeSample s = ExtractLine(line.data(), 48, 0, 47, p);
      ASSERT_TRUE(s.valid);
      sum_sq += (s.v - centre) * (s.v - centre);
      ++n;
    }
    EXPECT_LT(std::sqrt(sum_sq / n), m == ExtractorMethod::kPeak ? 0.35 : 0.05) << MethodName(m);
  }
}

TEST(StripeExtractorTest, NoStripeIsInvalid) {
  std::vector<float> dark(64, 0.0f), dim = Stripe(64, 30, 1.5, 0.01, true);
  for (auto m : {ExtractorMethod::kCentreOfGravity,
                 ExtractorMethod::kGaussian3,
                 ExtractorMethod::kOGorman}) {
    ExtractorParams p;
    p.method = m;
    EXPECT_FALSE(ExtractLine(dark.data(), 64, 0, 63, p).valid);
    EXPECT_FALSE(ExtractLine(dim.data(), 64, 0, 63, p).valid);  // below min_peak
  }
}

TEST(StripeExtractorTest, SkewedStripeEveryMethod) {
  // A straight Gaussian stripe (sigma 1.5 px) at an angle to the pixel grid; the true row at column
  // u is known exactly.
  struct Bound {
    ExtractorMethod m;
    double rms;
  };
  const std::vector<Bound> bounds = {{ExtractorMethod::kPeak, 0.35},
                                     {ExtractorMethod::kCentreOfGravity, 0.02},
                                     {ExtractorMethod::kParabola, 0.025},
                                     {ExtractorMethod::kGaussian3, 1e-4},
                                     {ExtractorMethod::kBlaisRioux, 0.015},
                                     {ExtractorMethod::kSteger, 0.015},
                                     {ExtractorMethod::kOGorman, 0.012}};
  for (double deg : {0.0, 10.0, 30.0, 45.0}) {
    const double th = deg * M_PI / 180, s = 1.5;
    cv::Mat img(120, 80, CV_32FC1);
    auto truth = [&](double u) { return 60.3 + std::tan(th) * (u - 40); };
    for (int v = 0; v < 120; ++v)
      for (int u = 0; u < 80; ++u) {
        const double d = (v - truth(u)) * std::cos(th);
        img.at<float>(v, u) = static_cast<float>(0.8 * std::exp(-d * d / (2 * s * s)));
      }
    for (const auto& b : bounds) {
      ExtractorParams p;
      p.method = b.m;
      p.window_px = 12;
      const StripeProfile prof = ExtractStripe(img, p);
      double ss = 0;
      int n = 0;
      for (int u = 10; u < 70; ++u) {
        if (!prof[u].valid) continue;
        ss += std::pow(prof[u].v - truth(u), 2);
        ++n;
      }
      EXPECT_GE(n, 55) << MethodName(b.m) << " at " << deg << " deg";
      EXPECT_LT(std::sqrt(ss / n), b.rms) << MethodName(b.m) << " at " << deg << " deg";
    }
  }
}

TEST(StripeExtractorTest, EveryMethodHasAName) {
  EXPECT_EQ(AllMethods().size(), 7u);
  for (auto m : AllMethods()) EXPECT_EQ(ParseMethod(MethodName(m), "test"), m);
}

TEST(StripeExtractorTest, WindowLimitsTheSearch) {
  auto line = Stripe(64, 10, 1.5, 0.8, true);
  const auto second = Stripe(64, 50, 1.5, 0.5, true);
  for (int k = 0; k < 64; ++k) line[k] += second[k];
  ExtractorParams p;
  EXPECT_NEAR(ExtractLine(line.data(), 64, 0, 63, p).v, 10, 0.02);
  EXPECT_NEAR(ExtractLine(line.data(), 64, 30, 63, p).v, 50, 0.02);
}

TEST(StripeExtractorTest, ImageColumnsAreSensorLines) {
  cv::Mat img(80, 5, CV_32FC1, cv::Scalar(0));
  for (int u = 0; u < 5; ++u) {
    const auto col = Stripe(80, 40 + 0.2 * u, 1.5, 0.8, true);
    for (int v = 0; v < 80; ++v) img.at<float>(v, u) = col[v];
  }
  const StripeProfile prof = ExtractStripe(img, ExtractorParams{});
  ASSERT_EQ(prof.size(), 5u);
  for (int u = 0; u < 5; ++u) {
    ASSERT_TRUE(prof[u].valid);
    EXPECT_NEAR(prof[u].v, 40 + 0.2 * u, 0.01);
    EXPECT_NEAR(prof[u].quality, prof[u].peak, 1e-12);
  }
}

TEST(StripeExtractorTest, ParamsFromYaml) {
  const auto p =
      LoadExtractorParams(LoadYamlString("method: ogorman\nwindow_px: 5\nedge_level: 0.4"));
  EXPECT_EQ(p.method, ExtractorMethod::kOGorman);
  EXPECT_EQ(p.window_px, 5);
  EXPECT_EQ(p.edge_level, 0.4);
  EXPECT_THROW(LoadExtractorParams(LoadYamlString("method: sobel")), Error);
  EXPECT_THROW(LoadExtractorParams(LoadYamlString("edge_level: 1.0")), Error);
  EXPECT_THROW(LoadExtractorParams(LoadYamlString("windows: 3")), Error);
}

TEST(StripeExtractorTest, SixteenBitImagesScaleToFullScale) {
  cv::Mat m(2, 2, CV_16UC1, cv::Scalar(65535));
  EXPECT_FLOAT_EQ(ToFloatImage(m).at<float>(0, 0), 1.0f);
}

}  // namespace
}  // namespace povscan::image_proc

namespace povscan::image_proc {
namespace {

TEST(StripeExtractorBackgroundTest, AutoBackgroundRemovesADarkLevel) {
  std::vector<float> line(64);
  for (int k = 0; k < 64; ++k) line[k] = 0.1f + 0.7f * std::exp(-(k - 30.3) * (k - 30.3) / 4.5);
  ExtractorParams fixed, autob;
  fixed.method = autob.method = ExtractorMethod::kCentreOfGravity;
  fixed.background = 0.1;
  autob.background = -1;
  const auto a = ExtractLine(line.data(), 64, 0, 63, fixed),
             b = ExtractLine(line.data(), 64, 0, 63, autob);
  ASSERT_TRUE(a.valid && b.valid);
  EXPECT_NEAR(b.v, a.v, 1e-6);
  EXPECT_EQ(LoadExtractorParams(LoadYamlString("background: auto")).background, -1);
}

}  // namespace
}  // namespace povscan::image_proc
