#include "image_proc/stripe_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <tuple>

#include "core/error.h"
#include "tests/test_utilities/eigen_matchers.h"

namespace povscan::image_proc {
namespace {

constexpr int kRows = 160;
constexpr double kBackground = 0.01;

// Area-sampled Gaussian stripe of sigma `left` before its centre `c` and `right` after it (the
// same sigma on both sides: a clean stripe), peak `a` above the background, added to `x`.
void AddStripe(std::vector<float>* x, double c, double left, double right, double a) {
  for (int k = 0; k < static_cast<int>(x->size()); ++k) {
    const double s = k < c ? left : right;
    (*x)[k] += static_cast<float>(a * std::exp(-(k - c) * (k - c) / (2 * s * s)));
  }
}

std::vector<float> Line(double noise = 0, unsigned seed = 1) {
  std::vector<float> x(kRows, static_cast<float>(kBackground));
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0, 1);
  if (noise > 0)
    for (float& v : x) v += static_cast<float>(noise * n(rng));
  return x;
}

// An image of `cols` identical columns `line`.
cv::Mat Image(const std::vector<float>& line, int cols) {
  cv::Mat m(kRows, cols, CV_32FC1);
  for (int r = 0; r < kRows; ++r)
    for (int u = 0; u < cols; ++u) m.at<float>(r, u) = line[r];
  return m;
}

void SetColumn(cv::Mat* m, int u, const std::vector<float>& line) {
  for (int r = 0; r < kRows; ++r) m->at<float>(r, u) = line[r];
}

// The one candidate of one column line, through ExtractCandidates.
StripeCandidate Judge(const std::vector<float>& line, const StripeQualityParams& q = {}) {
  ExtractorParams p;
  p.background = -1;  // estimated, as with a sensor model
  const CandidateImage c = ExtractCandidates(Image(line, 1), p, q);
  EXPECT_EQ(c[0].size(), 1u);
  return c[0].empty() ? StripeCandidate{} : c[0][0];
}

TEST(StripeQualityTest, CleanGaussianStripePassesEveryCheck) {
  auto x = Line(0.001);
  AddStripe(&x, 30.3, 1.6, 1.6, 0.4);
  const StripeCandidate c = Judge(x);
  EXPECT_EQ(c.reason, RejectReason::kKept);
  EXPECT_TRUE(c.sample.valid);
  EXPECT_NEAR(c.sample.v, 30.3, 0.05);
  EXPECT_NEAR(c.measures.sigma_px, 1.6, 0.1);
  EXPECT_LT(c.measures.asymmetry, 0.05);
  EXPECT_GT(c.measures.snr, 100);
  EXPECT_EQ(c.measures.saturated, 0);
}

TEST(StripeQualityTest, TooWideStripeFailsTheWidthCheck) {
  auto x = Line(0.001);
  AddStripe(&x, 80, 9, 9, 0.4);  // wider than any image of the sheet
  EXPECT_EQ(Judge(x).reason, RejectReason::kWidth);
}

TEST(StripeQualityTest, SinglePixelSpikeFailsTheWidthCheck) {
  auto x = Line();
  AddStripe(&x, 30, 0.25, 0.25, 0.4);  // a hot pixel: its FWHM is at most one pixel
  const StripeQualityParams q;
  ExtractorParams p;
  p.background = -1;
  p.min_flank_ratio = 0;  // let it past the flank test, to reach the width check
  const CandidateImage c = ExtractCandidates(Image(x, 1), p, q);
  ASSERT_EQ(c[0].size(), 1u);
  EXPECT_EQ(c[0][0].reason, RejectReason::kWidth);
  EXPECT_LT(c[0][0].measures.sigma_px, q.min_sigma_px);
}

TEST(StripeQualityTest, AsymmetricStripeFailsTheSymmetryCheck) {
  auto x = Line(0.001);
  AddStripe(&x, 30, 2.0, 0.9, 0.4);  // cut short on one side, as a sheet half off an edge
  const StripeCandidate c = Judge(x);
  EXPECT_EQ(c.reason, RejectReason::kSymmetry);
  EXPECT_GT(c.measures.asymmetry, StripeQualityParams{}.max_asymmetry);
}

// A glint wider than any sheet image: 13 clipped samples, more than max_saturated_px (8).
TEST(StripeQualityTest, AGlintWiderThanAnyStripeFailsTheSaturationCheck) {
  auto x = Line(0.001);
  AddStripe(&x, 30, 3, 3, 10);
  for (float& v : x) v = std::min(v, 1.0f);  // clipped at full scale
  const StripeCandidate c = Judge(x);
  EXPECT_EQ(c.reason, RejectReason::kSaturation);
  EXPECT_GT(c.measures.saturated, StripeQualityParams{}.max_saturated_px);
}

// A stripe clipped over one to four samples passes every check, and its row is the midpoint of
// its half-maximum crossings: within 0.05 px of the centre at every phase (the three-point fits
// are up to 0.45 px off on such a top). max_saturated_px 0 refuses it.
TEST(StripeQualityTest, AClippedStripeIsKeptAndCentredByItsHalfMaximum) {
  for (double phase : {0.0, 0.05, 0.3, 0.5, 0.8})
    for (double a : {1.05, 1.2, 1.6}) {
      auto x = Line(0.001);
      AddStripe(&x, 30 + phase, 1.6, 1.6, a);
      for (float& v : x) v = std::min(v, 1.0f);
      for (auto method : {ExtractorMethod::kGaussian3, ExtractorMethod::kCentreOfGravity}) {
        ExtractorParams p;
        p.background = -1;
        p.method = method;
        const CandidateImage cands = ExtractCandidates(Image(x, 1), p, {});
        ASSERT_EQ(cands[0].size(), 1u);
        const StripeCandidate& c = cands[0][0];
        EXPECT_EQ(c.reason, RejectReason::kKept) << phase << " " << a;
        EXPECT_GE(c.measures.saturated, 1);
        EXPECT_LE(c.measures.saturated, 4);
        EXPECT_NEAR(c.sample.v, 30 + phase, 0.05) << phase << " " << a;
      }
      StripeQualityParams strict;
      strict.max_saturated_px = 0;
      EXPECT_EQ(Judge(x, strict).reason, RejectReason::kSaturation);
    }
}

// An edge hides the upper half of a stripe (sigma 1 px, centre 80.4); above it a face the sheet
// grazes glows dimly. The visible half passes the width and symmetry checks, but the glow lies
// where the stripe's own Gaussian is dark: at 20 % of the peak it fails, at 5 % (within what
// noise gives a clean stripe, below) it does not.
TEST(StripeQualityTest, AnotherSurfacesLightBesideACutStripeFailsTheShoulderCheck) {
  for (const double glow : {0.2, 0.05}) {
    auto x = Line(0.001);
    for (int k = 0; k < kRows; ++k)
      x[k] += static_cast<float>(k >= 80 ? 0.3 * std::exp(-(k - 80.4) * (k - 80.4) / 2)
                                         : glow * 0.3 * std::exp(-(k - 78.0) * (k - 78.0) / 12.5));
    const StripeCandidate c = Judge(x);
    EXPECT_NEAR(c.measures.shoulder, glow, 0.02) << glow;
    EXPECT_LT(c.measures.asymmetry, StripeQualityParams{}.max_asymmetry) << glow;
    EXPECT_EQ(c.reason, glow > 0.1 ? RejectReason::kShoulder : RejectReason::kKept) << glow;
  }
  StripeQualityParams off;
  off.max_shoulder = 0;
  auto x = Line(0.001);
  for (int k = 0; k < kRows; ++k)
    x[k] += static_cast<float>(k >= 80 ? 0.3 * std::exp(-(k - 80.4) * (k - 80.4) / 2)
                                       : 0.06 * std::exp(-(k - 78.0) * (k - 78.0) / 12.5));
  EXPECT_EQ(Judge(x, off).reason, RejectReason::kKept);
}

// A ghost resolved from the stripe beside it (a second maximum, as a shiny wall mirrors the
// stripe next to its foot) leaves the stripe's centre alone: its light is no shoulder.
TEST(StripeQualityTest, AResolvedGhostBesideAStripeIsNoShoulder) {
  auto x = Line(0.001);
  AddStripe(&x, 80.2, 1, 1, 0.3);
  AddStripe(&x, 76, 0.8, 0.8, 0.13);
  const StripeCandidate c = Judge(x);
  EXPECT_NEAR(c.sample.v, 80.2, 0.1);
  EXPECT_LT(c.measures.shoulder, 0.02);
  EXPECT_EQ(c.reason, RejectReason::kKept);
}

// Clean stripes from the far limit's width to the near limit's, at every phase, with 5 %
// speckle on each sample and background noise: none has a shoulder.
TEST(StripeQualityTest, CleanStripesWithSpeckleHaveNoShoulder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> phase(-0.5, 0.5);
  std::normal_distribution<double> n(0, 1);
  for (const double sigma : {0.7, 1.2, 2.5, 4.0}) {
    double worst = 0;
    for (int t = 0; t < 200; ++t) {
      auto x = Line(0.001, t + 1);
      const double c = 80 + phase(rng);
      for (int k = 0; k < kRows; ++k)
        x[k] += static_cast<float>(0.3 * std::exp(-(k - c) * (k - c) / (2 * sigma * sigma)) *
                                   (1 + 0.05 * n(rng)));
      const StripeCandidate s = Judge(x);
      worst = std::max(worst, s.measures.shoulder);
      ASSERT_LE(s.measures.shoulder, StripeQualityParams{}.max_shoulder) << sigma << " " << t;
    }
    EXPECT_GT(worst, 0.01) << sigma;  // measured, not skipped
  }
}

TEST(StripeQualityTest, LowContrastStripeFailsTheContrastCheck) {
  auto x = Line(0.01, 7);          // noise sigma 0.01
  AddStripe(&x, 30, 3, 3, 0.035);  // above min_peak (0.02) but 3.5 noise sigmas: below 6
  StripeQualityParams q;
  q.max_candidates = 1;  // the brightest: the noise has its own local maxima above min_peak
  const StripeCandidate c = Judge(x, q);
  EXPECT_EQ(c.reason, RejectReason::kContrast);
  EXPECT_LT(c.measures.snr, 6);
}

TEST(StripeQualityTest, CutStripeFailsTheFlankTestAndSaysSo) {
  auto x = Line(0.001);
  AddStripe(&x, 30, 1.6, 1.6, 0.4);
  for (int k = 31; k < kRows; ++k) x[k] = static_cast<float>(kBackground);  // an occlusion edge
  EXPECT_EQ(Judge(x).reason, RejectReason::kFlank);
}

TEST(StripeQualityTest, NeighboursChooseTheConsistentCandidate) {
  auto clean = Line(0.001);
  AddStripe(&clean, 20, 1.6, 1.6, 0.3);
  cv::Mat img = Image(clean, 11);
  auto two = clean;
  AddStripe(&two, 45, 1.6, 1.6, 0.5);  // a brighter ghost in column 5 only
  SetColumn(&img, 5, two);
  ExtractorParams p;
  p.background = -1;
  const StripeQualityParams q;
  CandidateImage c = ExtractCandidates(img, p, q);
  ASSERT_EQ(c[5].size(), 2u);
  EXPECT_NEAR(c[5][0].sample.v, 45, 0.1);  // brightest first
  const StripeProfile prof = SelectCandidates(&c, q);
  ASSERT_TRUE(prof[5].valid);
  EXPECT_NEAR(prof[5].v, 20, 0.1);
  EXPECT_EQ(c[5][0].reason, RejectReason::kNotSelected);
  EXPECT_EQ(c[5][1].reason, RejectReason::kKept);
}

TEST(StripeQualityTest, DimLastColumnOfASegmentIsRejected) {
  auto lit = Line(0.001), dim = Line(0.001), dark = Line(0.001);
  AddStripe(&lit, 30, 1.6, 1.6, 0.4);
  AddStripe(&dim, 30, 1.6, 1.6, 0.06);  // the PSF's spill past the segment's end
  cv::Mat img = Image(dark, 12);
  for (int u = 0; u < 6; ++u) SetColumn(&img, u, lit);
  SetColumn(&img, 6, dim);
  ExtractorParams p;
  p.background = -1;
  const StripeQualityParams q;
  CandidateImage c = ExtractCandidates(img, p, q);
  const StripeProfile prof = SelectCandidates(&c, q);
  EXPECT_FALSE(prof[6].valid);
  ASSERT_EQ(c[6].size(), 1u);
  EXPECT_EQ(c[6][0].reason, RejectReason::kSegmentEnd);
  EXPECT_TRUE(prof[5].valid);  // a fully lit end column stays
  EXPECT_TRUE(prof[0].valid);  // the image's edge is no segment end
  for (int u = 7; u < 12; ++u) EXPECT_TRUE(c[u].empty());
}

// The column where an edge cuts a face's stripe off its core keeps only the tail, rows from the
// centre line (too far to continue it) and no brighter than the neighbour's stripe there: a
// segment end. A dimmer stripe the neighbour's tail cannot explain, and a steep stripe whose
// columns are each rows apart, are kept.
TEST(StripeQualityTest, AColumnHoldingOnlyItsNeighboursTailIsASegmentEnd) {
  auto lit = Line(0.001), dark = Line(0.001);
  AddStripe(&lit, 30, 1.6, 1.6, 0.4);
  ExtractorParams p;
  p.background = -1;
  const StripeQualityParams q;
  // The neighbour's Gaussian at 3 px: 0.4 exp(-9 / 5.12) = 0.069, so it explains a peak up to
  // that, at least 0.035; a peak of 0.15 it reaches only within 2.2 px.
  for (const double a : {0.035, 0.15}) {
    auto tail = dark;
    AddStripe(&tail, 33, 0.7, 0.7, a);
    cv::Mat img = Image(dark, 12);
    for (int u = 0; u < 6; ++u) SetColumn(&img, u, lit);
    SetColumn(&img, 6, tail);
    CandidateImage c = ExtractCandidates(img, p, q);
    const StripeProfile prof = SelectCandidates(&c, q);
    ASSERT_EQ(c[6].size(), 1u) << a;
    EXPECT_NEAR(c[6][0].sample.v, 33, 0.1) << a;
    EXPECT_EQ(prof[6].valid, a > 0.1) << a;
    EXPECT_EQ(c[6][0].reason, a > 0.1 ? RejectReason::kKept : RejectReason::kSegmentEnd) << a;
    EXPECT_TRUE(prof[5].valid) << a;
  }
  cv::Mat steep = Image(dark, 8);
  for (int u = 0; u < 8; ++u) {
    auto line = dark;
    AddStripe(&line, 20 + 3 * u, 1.6, 1.6, 0.3);
    SetColumn(&steep, u, line);
  }
  CandidateImage c = ExtractCandidates(steep, p, q);
  const StripeProfile prof = SelectCandidates(&c, q);
  for (int u = 0; u < 8; ++u) EXPECT_TRUE(prof[u].valid) << u;
}

// The alternatives a later step may take (PassedOverCandidates): a passed-over candidate that
// continues a stripe on both sides is one; the spill past a segment's end (passed over for the
// floor in the same column) is not, as the choice would have refused it too.
TEST(StripeQualityTest, PassedOverCandidatesLeaveOutDimSegmentEnds) {
  auto floor = Line(0.001);
  AddStripe(&floor, 60, 1.6, 1.6, 0.3);
  auto top = floor, spill = floor, ghost = floor;
  AddStripe(&top, 30, 1.6, 1.6, 0.4);     // a step's top in columns 0-5, above the floor
  AddStripe(&spill, 30, 1.6, 1.6, 0.06);  // column 6: the top's spill past its end
  AddStripe(&ghost, 95, 1.6, 1.6, 0.5);   // columns 8-10: a brighter line beyond the floor
  cv::Mat img = Image(floor, 12);
  for (int u = 0; u < 6; ++u) SetColumn(&img, u, top);
  SetColumn(&img, 6, spill);
  for (int u = 8; u < 11; ++u) SetColumn(&img, u, ghost);
  ExtractorParams p;
  p.background = -1;
  const StripeQualityParams q;
  CandidateImage c = ExtractCandidates(img, p, q);
  const StripeProfile prof = SelectCandidates(&c, q);
  ASSERT_TRUE(prof[6].valid);
  EXPECT_NEAR(prof[6].v, 60, 0.1);  // the floor continues; the spill is passed over...
  ASSERT_EQ(c[6].size(), 2u);
  const auto alternatives = PassedOverCandidates(c, q);
  EXPECT_TRUE(alternatives[6].empty());  // ...and is no alternative
  // In the middle ghost column the floor is chosen (it continues more columns) and the ghost,
  // which continues on both sides, is an alternative.
  ASSERT_TRUE(prof[9].valid);
  EXPECT_NEAR(prof[9].v, 60, 0.1);
  ASSERT_EQ(alternatives[9].size(), 1u);
  EXPECT_NEAR(alternatives[9][0].v, 95, 0.1);
}

// The one candidate of one column line, judged against a face-on sigma of `face_on` px (NaN: not
// judged) and an image blur of `blur` px.
StripeCandidate JudgeWidth(const std::vector<float>& line,
                           double face_on,
                           double blur,
                           const StripeQualityParams& q = {}) {
  ExtractorParams p;
  p.background = -1;
  StripeWidthReference w{cv::Mat(kRows, 1, CV_32FC1, cv::Scalar(face_on)), blur};
  const CandidateImage c = ExtractCandidates(Image(line, 1), p, q, 0, -1, "", &w);
  EXPECT_EQ(c[0].size(), 1u);
  return c[0].empty() ? StripeCandidate{} : c[0][0];
}

TEST(StripeQualityTest, AStripeFarNarrowerThanFaceOnFailsTheForeshorteningCheck) {
  // A face-on sheet image of sigma 1.6 px: the same stripe passes, one of sigma 1.0 (1.6 times
  // as narrow) too, one of 0.6 (2.7 times; its half maximum, linearly interpolated, measures
  // 0.7) fails; blurred by 0.5 px, 1.0 px is 0.87 px of the sheet's own, 1.85 times as narrow,
  // and 0.8 px is 0.62, 2.6 times.
  for (const auto& [sigma, blur, reason] : {std::tuple{1.6, 0.0, RejectReason::kKept},
                                            std::tuple{1.0, 0.0, RejectReason::kKept},
                                            std::tuple{0.6, 0.0, RejectReason::kForeshortened},
                                            std::tuple{1.0, 0.5, RejectReason::kKept},
                                            std::tuple{0.8, 0.5, RejectReason::kForeshortened}}) {
    auto x = Line(0.001);
    AddStripe(&x, 60.3, sigma, sigma, 0.4);
    const StripeCandidate c = JudgeWidth(x, 1.6, blur);
    EXPECT_EQ(c.reason, reason) << sigma << " " << blur;
    const double own = std::sqrt(c.measures.sigma_px * c.measures.sigma_px - blur * blur);
    EXPECT_NEAR(c.measures.foreshortening, 1.6f / own, 1e-9) << sigma << " " << blur;
  }
  // No wider than the blur: infinitely foreshortened.
  auto x = Line(0.001);
  AddStripe(&x, 60.3, 0.7, 0.7, 0.4);
  const StripeCandidate c = JudgeWidth(x, 1.6, 1.5);
  EXPECT_EQ(c.reason, RejectReason::kForeshortened);
  EXPECT_TRUE(std::isinf(c.measures.foreshortening));
}

TEST(StripeQualityTest, TheForeshorteningCheckNeedsAReferenceAndCanBeTurnedOff) {
  auto x = Line(0.001);
  AddStripe(&x, 60.3, 0.7, 0.7, 0.4);
  EXPECT_EQ(Judge(x).reason, RejectReason::kKept);  // no reference
  EXPECT_EQ(Judge(x).measures.foreshortening, 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(JudgeWidth(x, nan, 0).reason, RejectReason::kKept);  // a pixel off the sheet
  StripeQualityParams off;
  off.max_foreshortening = 0;
  EXPECT_EQ(JudgeWidth(x, 1.6, 0, off).reason, RejectReason::kKept);
  StripeQualityParams loose;
  loose.max_foreshortening = 2.5;
  EXPECT_EQ(JudgeWidth(x, 1.6, 0, loose).reason, RejectReason::kKept);
  // An earlier check's reason stands.
  auto cut = Line(0.001);
  AddStripe(&cut, 60.3, 0.7, 3, 0.4);
  EXPECT_EQ(JudgeWidth(cut, 1.6, 0).reason, RejectReason::kSymmetry);
  // The reference must be the image's size.
  ExtractorParams p;
  StripeWidthReference wrong{cv::Mat(kRows + 1, 1, CV_32FC1, cv::Scalar(1.6)), 0};
  EXPECT_THROW(ExtractCandidates(Image(x, 1), p, {}, 0, -1, "im", &wrong), Error);
}

TEST(StripeQualityTest, TheForeshorteningCheckReadsTheTableAtTheCandidatesPixel) {
  // Column 1 of three holds a stripe of sigma 0.6 px; rows from 20 on are extracted. The table is
  // 0.5 px (no stripe is narrower: nothing foreshortened) except at one pixel, where it is 3 px:
  // the stripe is refused only when the table is read at its own column and rounded row.
  for (const double centre : {60.3, 60.6}) {
    const int row = static_cast<int>(std::lround(centre));
    cv::Mat image = Image(Line(0.001), 3);
    auto x = Line(0.001);
    AddStripe(&x, centre, 0.6, 0.6, 0.4);
    SetColumn(&image, 1, x);
    StripeWidthReference w{cv::Mat(kRows, 3, CV_32FC1, cv::Scalar(0.5)), 0};
    w.face_on_sigma_px.at<float>(row, 1) = 3.0f;
    ExtractorParams p;
    p.background = -1;
    const CandidateImage c = ExtractCandidates(image, p, {}, 20, kRows - 1, "", &w);
    ASSERT_EQ(c[1].size(), 1u) << centre;
    EXPECT_NEAR(c[1][0].sample.v, centre, 0.1);
    EXPECT_EQ(c[1][0].reason, RejectReason::kForeshortened) << centre;
    w.face_on_sigma_px.at<float>(row, 1) = 0.5f;
    w.face_on_sigma_px.at<float>(row == 60 ? 61 : 60, 1) = 3.0f;  // the other row
    const CandidateImage d = ExtractCandidates(image, p, {}, 20, kRows - 1, "", &w);
    ASSERT_EQ(d[1].size(), 1u) << centre;
    EXPECT_EQ(d[1][0].reason, RejectReason::kKept) << centre;
  }
}

TEST(StripeQualityTest, AFlankRefusalIsNotJudgedAgainByTheForeshorteningCheck) {
  auto x = Line(0.001);
  AddStripe(&x, 30, 1.6, 1.6, 0.4);
  for (int k = 31; k < kRows; ++k) x[k] = static_cast<float>(kBackground);  // an occlusion edge
  EXPECT_EQ(JudgeWidth(x, 1.6, 0).reason, RejectReason::kFlank);
  EXPECT_EQ(JudgeWidth(x, 1.6, 0).measures.foreshortening, 0);
}

TEST(StripeQualityTest, YamlParametersAreStrict) {
  const auto q = LoadStripeQualityParams(
      LoadYamlString("{ min_snr: 4, max_asymmetry: 0.3, max_candidates: 2, max_shoulder: 0 }"));
  EXPECT_EQ(q.min_snr, 4);
  EXPECT_EQ(q.max_shoulder, 0);
  EXPECT_EQ(q.max_asymmetry, 0.3);
  EXPECT_EQ(q.max_candidates, 2);
  EXPECT_THROW(LoadStripeQualityParams(LoadYamlString("{ min_snrr: 4 }")), Error);
  EXPECT_THROW(LoadStripeQualityParams(LoadYamlString("{ max_asymmetry: 2 }")), Error);
  EXPECT_THROW(LoadStripeQualityParams(LoadYamlString("{ max_shoulder: 1.5 }")), Error);
  EXPECT_THROW(LoadStripeQualityParams(LoadYamlString("{ max_shoulder: .nan }")), Error);
  EXPECT_EQ(LoadStripeQualityParams(LoadYamlString("{ max_foreshortening: 0 }")).max_foreshortening,
            0);
  EXPECT_EQ(LoadStripeQualityParams(LoadYamlString("{ max_foreshortening: 3 }")).max_foreshortening,
            3);
  EXPECT_THROW(LoadStripeQualityParams(LoadYamlString("{ max_foreshortening: 0.5 }")), Error);
  EXPECT_THROW(LoadStripeQualityParams(LoadYamlString("{ max_foreshortening: -1 }")), Error);
  EXPECT_THROW(LoadStripeQualityParams(LoadYamlString("{ min_sigma_px: 9, max_sigma_px: 8 }")),
               Error);
}

TEST(StripeQualityTest, EveryReasonHasAName) {
  for (int i = 0; i < kRejectReasons; ++i)
    EXPECT_STRNE(RejectReasonName(static_cast<RejectReason>(i)), "?");
}

}  // namespace
}  // namespace povscan::image_proc
