#include "calib/target_detection.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

namespace povscan::calib {

namespace {

using Eigen::Vector2d;

double Sample(const cv::Mat& img, const Vector2d& p) {
  const int x = static_cast<int>(std::floor(p.x())), y = static_cast<int>(std::floor(p.y()));
  if (x < 0 || y < 0 || x + 1 >= img.cols || y + 1 >= img.rows) return -1;
  const double fx = p.x() - x, fy = p.y() - y;
  return (1 - fy) * ((1 - fx) * img.at<float>(y, x) + fx * img.at<float>(y, x + 1)) +
         fy * ((1 - fx) * img.at<float>(y + 1, x) + fx * img.at<float>(y + 1, x + 1));
}

// The image of target-plane point (x, y) under the homography of one ordering.
Vector2d Map(const cv::Mat& H, double x, double y) {
  const cv::Mat q = H * (cv::Mat_<double>(3, 1) << x, y, 1);
  return {q.at<double>(0) / q.at<double>(2), q.at<double>(1) / q.at<double>(2)};
}

// The smallest blob area that keeps a grid of n discs: an eighth of the area of the (n-1)-th
// largest blob (the first disc is half the others' diameter, a quarter of their area). Noise
// blobs are smaller than that; on a clean image it changes nothing.
float GridMinArea(const cv::Mat& smooth, cv::SimpleBlobDetector::Params bp, size_t n) {
  std::vector<cv::KeyPoint> blobs;
  cv::SimpleBlobDetector::create(bp)->detect(smooth, blobs);
  if (n < 2 || blobs.size() < n) return bp.minArea;
  std::vector<float> d;
  for (const auto& b : blobs) d.push_back(b.size);  // diameters
  std::nth_element(d.begin(), d.begin() + (n - 2), d.end(), std::greater<float>());
  return std::max(bp.minArea, 0.125f * static_cast<float>(M_PI) / 4 * d[n - 2] * d[n - 2]);
}

// The darkness-weighted centroid of the disc near `p` over a window of `radius`, and in *dark
// the count of its pixels below the level halfway between the plate (the window's 90th
// percentile) and the disc (its 2nd). The weights are how far below that level a pixel lies, so
// that the plate's noise weighs nothing (with the plate itself as the level, industrial_cmos's
// speckle moved centres by 0.25 px RMS; with the halfway level 0.05 px, measured on
// TargetDetectionTest's image).
cv::Point2f DiscCentroid(const cv::Mat& f, cv::Point2f p, double radius, int* dark) {
  const int x0 = std::max(0, static_cast<int>(p.x - radius)),
            x1 = std::min(f.cols - 1, static_cast<int>(p.x + radius) + 1);
  const int y0 = std::max(0, static_cast<int>(p.y - radius)),
            y1 = std::min(f.rows - 1, static_cast<int>(p.y + radius) + 1);
  auto inside = [&](int x, int y) { return std::hypot(x - p.x, y - p.y) <= radius; };
  std::vector<float> v;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      if (inside(x, y)) v.push_back(f.at<float>(y, x));
  *dark = 0;
  if (v.size() < 9) return p;
  std::nth_element(v.begin(), v.begin() + v.size() * 9 / 10, v.end());
  const double plate = v[v.size() * 9 / 10];
  std::nth_element(v.begin(), v.begin() + v.size() / 50, v.end());
  const double level = 0.5 * (plate + v[v.size() / 50]);
  double sw = 0, sx = 0, sy = 0;
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      if (inside(x, y)) {
        const double w = std::max(0.0, level - f.at<float>(y, x));
        sw += w, sx += w * x, sy += w * y;
        *dark += w > 0;
      }
  if (!(sw > 0)) return p;
  return {static_cast<float>(sx / sw), static_cast<float>(sy / sw)};
}

// Refines each disc's centre (DiscCentroid over 0.45 x the grid's spacing, twice: the blob
// detector's centre is a mean over thresholds of a noisy outline) and checks that every feature
// is a disc of the grid's size: false if one not at a corner of the grid is darker over less than
// half the median disc's area (a noise blob or a cut disc taken into the grid), or a corner one
// less than a tenth (the first disc, at a corner, is half the others' diameter).
bool RefineDiscCentres(const cv::Mat& image, int cols, std::vector<cv::Point2f>* centres) {
  cv::Mat f;
  image.convertTo(f, CV_32F);
  std::vector<cv::Point2f>& c = *centres;
  const int n = static_cast<int>(c.size()), rows = n / cols;
  double spacing = 1e300;
  for (int i = 0; i < n; ++i) {  // the nearest neighbours along the rows and the columns
    if ((i + 1) % cols != 0)
      spacing = std::min(spacing, static_cast<double>(cv::norm(c[i + 1] - c[i])));
    if (i + cols < n)
      spacing = std::min(spacing, static_cast<double>(cv::norm(c[i + cols] - c[i])));
  }
  const double radius = 0.45 * spacing;
  if (!(radius >= 2)) return true;
  std::vector<int> dark(n);
  for (int i = 0; i < n; ++i)
    for (int round = 0; round < 2; ++round) c[i] = DiscCentroid(f, c[i], radius, &dark[i]);
  std::vector<int> sorted = dark;
  std::nth_element(sorted.begin(), sorted.begin() + n / 2, sorted.end());
  const double median = sorted[n / 2];
  for (int i = 0; i < n; ++i) {
    const int r = i / cols, k = i % cols;
    const bool corner = (r == 0 || r == rows - 1) && (k == 0 || k == cols - 1);
    if (dark[i] < (corner ? 0.1 : 0.5) * median) return false;
  }
  return true;
}

}  // namespace

const EnumNames<CornerRefinement>& CornerRefinementNames() {
  static const EnumNames<CornerRefinement> names = {{"none", CornerRefinement::kNone},
                                                    {"subpix", CornerRefinement::kSubPix}};
  return names;
}

std::optional<std::vector<Vector2d>> DetectTarget(const cv::Mat& image,
                                                  const CalibrationTarget& t,
                                                  CornerRefinement refinement) {
  double max_v = 0;
  cv::minMaxLoc(image, nullptr, &max_v);
  if (!(max_v > 0)) return std::nullopt;
  cv::Mat img8;
  image.convertTo(img8, CV_8U, 255.0 / max_v);
  const cv::Size size(t.cols, t.rows);
  std::vector<cv::Point2f> found;
  bool ok = false;
  if (t.pattern == TargetPattern::kChessboard) {
    ok = cv::findChessboardCornersSB(
        img8, size, found, cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
  } else {
    // Sensor noise roughens the discs' outlines: no convexity test, and a light blur first. Its
    // speckle also makes many small dark blobs among which the grid search fails: blobs smaller
    // than the grid's own are left out (GridMinArea), and each centre is then refined on the
    // float image (RefineDiscCentres).
    cv::SimpleBlobDetector::Params bp;
    bp.minArea = 4;
    bp.maxArea = 1e5;
    bp.minDistBetweenBlobs = 2;
    bp.filterByConvexity = false;
    bp.minInertiaRatio = 0.05;
    cv::Mat smooth;
    cv::GaussianBlur(img8, smooth, cv::Size(0, 0), 0.8);
    bp.minArea = GridMinArea(smooth, bp, static_cast<size_t>(t.cols) * t.rows);
    ok = cv::findCirclesGrid(
        smooth, size, found, cv::CALIB_CB_SYMMETRIC_GRID, cv::SimpleBlobDetector::create(bp));
    if (ok && found.size() == static_cast<size_t>(t.cols) * t.rows)
      ok = RefineDiscCentres(image, t.cols, &found);
  }
  if (!ok || found.size() != static_cast<size_t>(t.cols * t.rows)) return std::nullopt;
  if (t.pattern == TargetPattern::kChessboard && refinement == CornerRefinement::kSubPix) {
    // A window of a third of the closest corner spacing: the corner's own four squares only.
    double spacing = 1e300;
    for (int r = 0; r < t.rows; ++r)
      for (int c = 0; c + 1 < t.cols; ++c)
        spacing = std::min(
            spacing,
            static_cast<double>(cv::norm(found[r * t.cols + c + 1] - found[r * t.cols + c])));
    const int half = std::clamp(static_cast<int>(spacing / 3), 2, 12);
    cv::Mat f;
    image.convertTo(f, CV_32F);
    cv::cornerSubPix(f,
                     found,
                     cv::Size(half, half),
                     cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-5));
  }
  // The four walks of the grid: feature (r, c) of the target is found[index(r, c)].
  const std::vector<Eigen::Vector3d> f_T = t.Features_T();
  std::vector<cv::Point2f> plane(f_T.size());
  for (size_t i = 0; i < f_T.size(); ++i)
    plane[i] = cv::Point2f(static_cast<float>(f_T[i].x()), static_cast<float>(f_T[i].y()));
  double best_score = -1e300;
  std::optional<std::vector<Vector2d>> best;
  for (int flip = 0; flip < 4; ++flip) {
    std::vector<cv::Point2f> ordered(found.size());
    for (int r = 0; r < t.rows; ++r)
      for (int c = 0; c < t.cols; ++c) {
        const int rr = (flip & 1) ? t.rows - 1 - r : r, cc = (flip & 2) ? t.cols - 1 - c : c;
        ordered[r * t.cols + c] = found[rr * t.cols + cc];
      }
    // Seen from the front (z_T towards the camera), x_T then y_T turn clockwise in the image.
    const cv::Point2f ex = ordered[1] - ordered[0], ey = ordered[t.cols] - ordered[0];
    if (ex.x * ey.y - ex.y * ey.x >= 0) continue;
    const cv::Mat H = cv::findHomography(plane, ordered);
    if (H.empty()) continue;
    const double p = t.pitch_mm;
    double score = 0;
    if (t.pattern == TargetPattern::kChessboard) {
      // Square (i, j) between the corners is light when i + j is even
      // (scene_gen/calibration_scene.cc): every inner square votes.
      for (int j = 0; j + 1 < t.rows; ++j)
        for (int i = 0; i + 1 < t.cols; ++i) {
          const double v = Sample(image, Map(H, (i + 0.5) * p, (j + 0.5) * p));
          if (v >= 0) score += (i + j) % 2 == 0 ? v : -v;
        }
    } else {
      // The first disc is half the size: its ring at 0.75 r is light, the last disc's dark.
      const double r = 0.375 * t.circle_diameter_mm;
      const double xl = (t.cols - 1) * p, yl = (t.rows - 1) * p;
      for (int k = 0; k < 8; ++k) {
        const double a = k * M_PI / 4;
        score += Sample(image, Map(H, r * std::cos(a), r * std::sin(a))) -
                 Sample(image, Map(H, xl + r * std::cos(a), yl + r * std::sin(a)));
      }
    }
    if (score > best_score) {
      best_score = score;
      std::vector<Vector2d> out(ordered.size());
      for (size_t i = 0; i < ordered.size(); ++i) out[i] = Vector2d(ordered[i].x, ordered[i].y);
      best = out;
    }
  }
  return best_score > 0 ? best : std::nullopt;
}

}  // namespace povscan::calib
