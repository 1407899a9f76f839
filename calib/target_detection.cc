#include "calib/target_detection.h"

#include <Eigen/Eigenvalues>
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

// Keys' (1981) cubic convolution kernel (a = -0.5) and its derivative.
double Keys(double x) {
  x = std::abs(x);
  if (x < 1) return (1.5 * x - 2.5) * x * x + 1;
  if (x < 2) return ((-0.5 * x + 2.5) * x - 4) * x + 2;
  return 0;
}
double KeysDerivative(double x) {
  const double s = x < 0 ? -1 : 1;
  x = std::abs(x);
  if (x < 1) return s * (4.5 * x - 5) * x;
  if (x < 2) return s * ((-1.5 * x + 5) * x - 4);
  return 0;
}

// The bicubic interpolant of `f` (CV_32FC1) at `p` and its gradient; false where its 4 x 4 taps
// leave the image.
bool SampleCubic(const cv::Mat& f, const Vector2d& p, double* value, Vector2d* gradient) {
  const int x0 = static_cast<int>(std::floor(p.x())), y0 = static_cast<int>(std::floor(p.y()));
  if (x0 < 1 || y0 < 1 || x0 + 2 >= f.cols || y0 + 2 >= f.rows) return false;
  double wx[4], dx[4], wy[4], dy[4];
  for (int i = 0; i < 4; ++i) {
    wx[i] = Keys(p.x() - (x0 - 1 + i)), dx[i] = KeysDerivative(p.x() - (x0 - 1 + i));
    wy[i] = Keys(p.y() - (y0 - 1 + i)), dy[i] = KeysDerivative(p.y() - (y0 - 1 + i));
  }
  double v = 0, gx = 0, gy = 0;
  for (int j = 0; j < 4; ++j) {
    const float* row = f.ptr<float>(y0 - 1 + j) + (x0 - 1);
    double rv = 0, rd = 0;
    for (int i = 0; i < 4; ++i) rv += wx[i] * row[i], rd += dx[i] * row[i];
    v += wy[j] * rv, gx += wy[j] * rd, gy += dy[j] * rv;
  }
  *value = v;
  *gradient = Vector2d(gx, gy);
  return true;
}

// The offsets d of the symmetry cost, one of each pair (d, -d), and their weights: a biweight
// taper (1 - |d|^2 / r^2)^2, so that what enters at the window's rim weighs little.
std::vector<std::pair<Vector2d, double>> SymmetryOffsets(double radius) {
  std::vector<std::pair<Vector2d, double>> out;
  const int r = static_cast<int>(std::floor(radius));
  for (int dy = 0; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      if (dy == 0 && dx <= 0) continue;
      const double q = (dx * dx + dy * dy) / (radius * radius);
      if (q < 1) out.push_back({Vector2d(dx, dy), (1 - q) * (1 - q)});
    }
  return out;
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

// The closest distance between neighbouring corners of a found grid, along its rows and columns.
double MinCornerSpacing(const std::vector<cv::Point2f>& found, int cols, int rows) {
  double spacing = 1e300;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      const cv::Point2f& p = found[r * cols + c];
      if (c + 1 < cols)
        spacing = std::min(spacing, static_cast<double>(cv::norm(found[r * cols + c + 1] - p)));
      if (r + 1 < rows)
        spacing = std::min(spacing, static_cast<double>(cv::norm(found[(r + 1) * cols + c] - p)));
    }
  return spacing;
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
  const double radius = 0.45 * MinCornerSpacing(c, cols, rows);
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

// A corner's symmetry window: its radius (0: the corner keeps the detector's position) and
// smoothing.
struct CornerWindow {
  double radius{0};
  double sigma{0};
};

// The window at `p`: `radius` and `sigma`, shrunk near the image's edge so that the window and the
// smoothing's 4 sigma fit, with sigma down to 1 px if need be; none under `smallest`.
CornerWindow WindowAt(cv::Point2f p, cv::Size image, double radius, double sigma, double smallest) {
  const double edge = std::min({p.x, p.y, image.width - 1 - p.x, image.height - 1 - p.y});
  for (double s : {sigma, std::min(sigma, 1.5), std::min(sigma, 1.0)}) {
    const double r = std::min(radius, edge - std::ceil(4 * s) - 4);
    if (r >= smallest) return {r, s};
  }
  return {};
}

// The shading over a board: log L(p) = a + q(p - mean), q a quadratic, fitted to the light
// squares' centres. A Lambertian plate under a point light is lit by a smooth L(p), and the shading
// of a corner's window is b = grad log L there.
struct BoardShading {
  Vector2d mean{0, 0};
  double scale{1};  // px of the unit of (p - mean)
  Eigen::Matrix<double, 5, 1> q{Eigen::Matrix<double, 5, 1>::Zero()};  // u, v, uu, uv, vv
  Vector2d At(const Vector2d& p) const {
    const Vector2d x = (p - mean) / scale;
    return Vector2d(q(0) + 2 * q(2) * x.x() + q(3) * x.y(),
                    q(1) + q(3) * x.x() + 2 * q(4) * x.y()) /
           scale;
  }
};

// The mean of `f` over the disc of `radius` at `p`; 0 if it leaves the image.
double DiscMean(const cv::Mat& f, const Vector2d& p, double radius) {
  const int r = static_cast<int>(std::ceil(radius));
  const int x0 = static_cast<int>(std::lround(p.x())), y0 = static_cast<int>(std::lround(p.y()));
  if (x0 - r < 0 || y0 - r < 0 || x0 + r >= f.cols || y0 + r >= f.rows) return 0;
  double sum = 0;
  int n = 0;
  for (int y = y0 - r; y <= y0 + r; ++y)
    for (int x = x0 - r; x <= x0 + r; ++x)
      if (std::hypot(x - p.x(), y - p.y()) <= radius) sum += f.at<float>(y, x), ++n;
  return n ? sum / n : 0;
}

// BoardShading from the light inner squares of the found grid (`cols` corners a row; the colour
// whose squares are brighter on average), each sampled over a disc of a fifth of the corner
// spacing at the mean of its four corners: the light squares carry the most signal, and a
// sensor's dark level matters least there. None (b = 0) from fewer than 12 light squares or
// centres that do not determine a quadratic.
BoardShading FitBoardShading(const cv::Mat& f,
                             const std::vector<cv::Point2f>& found,
                             int cols,
                             double spacing) {
  const int rows = static_cast<int>(found.size()) / cols;
  std::vector<std::pair<Vector2d, double>> squares[2];  // (centre, value) by colour
  double sum[2] = {0, 0};
  for (int j = 0; j + 1 < rows; ++j)
    for (int i = 0; i + 1 < cols; ++i) {
      Vector2d c(0, 0);
      for (int k : {j * cols + i, j * cols + i + 1, (j + 1) * cols + i, (j + 1) * cols + i + 1})
        c += 0.25 * Vector2d(found[k].x, found[k].y);
      const double v = DiscMean(f, c, 0.2 * spacing);
      if (!(v > 0)) continue;
      squares[(i + j) % 2].push_back({c, v});
      sum[(i + j) % 2] += v;
    }
  const auto& light = sum[0] / std::max<size_t>(1, squares[0].size()) >=
                              sum[1] / std::max<size_t>(1, squares[1].size())
                          ? squares[0]
                          : squares[1];
  BoardShading out;
  const int n = static_cast<int>(light.size());
  if (n < 12) return out;
  for (const auto& s : light) out.mean += s.first / n;
  for (const auto& s : light) out.scale = std::max(out.scale, (s.first - out.mean).norm());
  Eigen::MatrixXd A(n, 6);
  Eigen::VectorXd y(n);
  for (int k = 0; k < n; ++k) {
    const Vector2d x = (light[k].first - out.mean) / out.scale;
    A.row(k) << 1, x.x(), x.y(), x.x() * x.x(), x.x() * x.y(), x.y() * x.y();
    y(k) = std::log(light[k].second);
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 6) return BoardShading{};  // the squares do not span a quadratic (one row)
  out.q = qr.solve(y).tail<5>();
  return out;
}

// Refines a chessboard's corners in place as `refinement` says; false if one cannot be refined
// (the symmetry fit singular or leaving its window: the board is then not taken as found).
bool RefineCorners(const cv::Mat& image,
                   const CalibrationTarget& t,
                   CornerRefinement refinement,
                   std::vector<cv::Point2f>* found) {
  if (refinement == CornerRefinement::kNone) return true;
  const double spacing = MinCornerSpacing(*found, t.cols, t.rows);
  cv::Mat f;
  image.convertTo(f, CV_32F);
  if (refinement == CornerRefinement::kSubPix) {
    // A window of a third of the closest corner spacing: the corner's own four squares only.
    const int half = std::clamp(static_cast<int>(spacing / 3), 2, 12);
    cv::cornerSubPix(f,
                     *found,
                     cv::Size(half, half),
                     cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 100, 1e-5));
    return true;
  }
  // Within 0.4 of the spacing the window holds the corner's two edges only (the squares' far
  // sides lie a spacing away, times the sine of their angle, near 1 in any usable view); the
  // smoothing's 3 sigma stays inside the squares too (0.4 + 0.3 < 1). Near the image's edge the
  // window shrinks so that it and the smoothing's 4 sigma fit, with sigma down to 1 px if need
  // be; where no window of 4 px fits (about 12 px from the edge), or none of 2.5 px on a small
  // board, the corner keeps the detector's position: smaller windows were measured worse than
  // findChessboardCornersSB (TargetDetectionTest.SymmetryRefinementNearTheImageEdge).
  // Each corner is refined under the board's shading (FitBoardShading), which the squares' own
  // brightness measures. Fitted corner by corner instead, with the corner, it moved A's camera-0
  // plane offset (#13) from 6.97 to 18.6 um: in windows of 5-10 px the shading is poorly held
  // (docs/calibration.md).
  const double radius = std::min(20.0, 0.4 * spacing), sigma = std::min(2.0, 0.1 * spacing);
  const double smallest = std::min(4.0, std::max(2.5, radius));
  const BoardShading shading = FitBoardShading(f, *found, t.cols, spacing);
  for (cv::Point2f& p : *found) {
    const CornerWindow w = WindowAt(p, f.size(), radius, sigma, smallest);
    if (!w.radius) continue;
    const Vector2d start(p.x, p.y);
    // A board-wide fit extrapolated past its squares may say more than a window can hold: such a
    // corner is refined at even lighting rather than refused.
    Vector2d b = shading.At(start);
    if (!(b.norm() < 0.25 / w.radius)) b.setZero();
    const auto c = RefineCornerBySymmetry(f, start, w.radius, w.sigma, b);
    if (!c) return false;
    p = cv::Point2f(static_cast<float>(c->corner.x()), static_cast<float>(c->corner.y()));
  }
  return true;
}

}  // namespace

const EnumNames<CornerRefinement>& CornerRefinementNames() {
  static const EnumNames<CornerRefinement> names = {{"none", CornerRefinement::kNone},
                                                    {"subpix", CornerRefinement::kSubPix},
                                                    {"symmetry", CornerRefinement::kSymmetry}};
  return names;
}

namespace {

// One Gauss-Newton system of the symmetry cost under shading at x = (c, b) (c in patch
// coordinates, b the relative brightness gradient per px): pair d's residual is
// I(c + d)(1 - b.d) - I(c - d)(1 + b.d), zero where a point-symmetric pattern is lit by
// 1 + b.(p - c) (both sides are then R(d)(1 - (b.d)^2); docs/calibration.md). H and g over the
// pairs whose taps lie in the patch; returns the weight of those pairs.
double SymmetrySystem(const cv::Mat& patch,
                      const std::vector<std::pair<Vector2d, double>>& offsets,
                      const Eigen::Vector4d& x,
                      Eigen::Matrix4d* H,
                      Eigen::Vector4d* g) {
  H->setZero();
  g->setZero();
  const Vector2d c = x.head<2>(), b = x.tail<2>();
  double used = 0;
  for (const auto& [d, w] : offsets) {
    double v1, v2;
    Vector2d g1, g2;
    if (!SampleCubic(patch, c + d, &v1, &g1) || !SampleCubic(patch, c - d, &v2, &g2)) continue;
    const double s = b.dot(d);
    Eigen::Vector4d J;
    J << g1 * (1 - s) - g2 * (1 + s), -(v1 + v2) * d;
    *H += w * J * J.transpose();
    *g += w * (v1 * (1 - s) - v2 * (1 + s)) * J;
    used += w;
  }
  return used;
}

// One Gauss-Newton step of x = (c, b), b held if `hold_shading`; nullopt if the corner's block of
// the system is singular. Two edges crossing give gradients of the order of the contrast in both
// directions, a flat patch or a single edge (no curvature along it) does not; with b fitted, the
// corner's block with b eliminated (its Schur complement) must say so.
std::optional<Eigen::Vector4d> SymmetryStep(const Eigen::Matrix4d& H,
                                            const Eigen::Vector4d& g,
                                            bool hold_shading,
                                            double floor) {
  Eigen::Matrix2d Hcc = H.topLeftCorner<2, 2>();
  if (!hold_shading)
    Hcc -= H.topRightCorner<2, 2>() * H.bottomRightCorner<2, 2>().inverse() *
           H.bottomLeftCorner<2, 2>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(Hcc);
  if (!(eig.eigenvalues()(0) > floor)) return std::nullopt;
  Eigen::Vector4d step = Eigen::Vector4d::Zero();
  if (hold_shading)
    step.head<2>() = -H.topLeftCorner<2, 2>().ldlt().solve(g.head<2>());
  else
    step = -H.ldlt().solve(g);
  return step;
}

}  // namespace

std::optional<SymmetricCorner> RefineCornerBySymmetry(const cv::Mat& image,
                                                      const Vector2d& start,
                                                      double radius_px,
                                                      double sigma_px,
                                                      const std::optional<Vector2d>& shading) {
  if (!start.allFinite() || !(radius_px >= 2 && radius_px <= 100) ||
      !(sigma_px >= 0 && sigma_px <= 20) || (shading && !shading->allFinite()))
    return std::nullopt;
  // The image around the corner's reach, smoothed; the taps stay `margin` inside it, where the
  // smoothing (OpenCV's kernel reaches 4 sigma on float images) has seen no border. Near the
  // image's edge the pairs that leave it are dropped: each pair's term vanishes at the centre of
  // symmetry on its own, so dropping some biases nothing.
  const double reach = std::max(2.0, 0.5 * radius_px);
  const int margin = static_cast<int>(std::ceil(4 * sigma_px)) + 1;
  const int half = static_cast<int>(std::ceil(radius_px + reach)) + margin + 3;
  const cv::Rect roi = cv::Rect(static_cast<int>(std::floor(start.x())) - half,
                                static_cast<int>(std::floor(start.y())) - half,
                                2 * half + 1,
                                2 * half + 1) &
                       cv::Rect(0, 0, image.cols, image.rows);
  if (roi.width <= 2 * margin + 4 || roi.height <= 2 * margin + 4) return std::nullopt;
  cv::Mat smooth;
  image(roi).convertTo(smooth, CV_32F);
  if (sigma_px > 0) cv::GaussianBlur(smooth, smooth, cv::Size(0, 0), sigma_px);
  const cv::Mat patch =
      smooth(cv::Rect(margin, margin, roi.width - 2 * margin, roi.height - 2 * margin));
  const Vector2d origin(roi.x + margin, roi.y + margin);
  const auto offsets = SymmetryOffsets(radius_px);
  double total_weight = 0;
  for (const auto& o : offsets) total_weight += o.second;
  double lo, hi;
  cv::minMaxLoc(patch, &lo, &hi);
  const double contrast = hi - lo;  // a flat patch has no corner to find; NaN and inf fail here
  if (!(contrast > 1e-3 * std::max(std::abs(lo), std::abs(hi)))) return std::nullopt;
  Eigen::Vector4d x;
  x << start - origin, shading.value_or(Vector2d::Zero());
  for (int iteration = 0; iteration < 30; ++iteration) {
    Eigen::Matrix4d H;
    Eigen::Vector4d g;
    const double used = SymmetrySystem(patch, offsets, x, &H, &g);
    if (used < 0.5 * total_weight) return std::nullopt;
    const auto step = SymmetryStep(H, g, shading.has_value(), 1e-4 * used * contrast * contrast);
    if (!step) return std::nullopt;
    x += *step;
    if (!((x.head<2>() + origin - start).norm() <= reach) ||
        !(x.tail<2>().norm() < 0.5 / radius_px))
      return std::nullopt;
    // The smoothing moves a shaded junction's centre of symmetry: G * (R (1 + b.p)) is, to first
    // order in b, (1 + b.p) times G * R shifted by sigma^2 b (Gaussian's first moment), so the
    // fit lands sigma^2 b short of the corner.
    if (step->head<2>().norm() < 1e-6)
      return SymmetricCorner{x.head<2>() + origin + sigma_px * sigma_px * x.tail<2>(), x.tail<2>()};
  }
  return std::nullopt;  // no convergence in 30 steps: not a clean X-junction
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
  if (t.pattern == TargetPattern::kChessboard && !RefineCorners(image, t, refinement, &found))
    return std::nullopt;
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
