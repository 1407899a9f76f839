#include "calib/estimation.h"

#include <Eigen/SVD>
#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <optional>

#include "core/error.h"

namespace povscan::calib {

using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

std::vector<cv::Point3f> Object(const TargetView& v) {
  std::vector<cv::Point3f> out;
  for (const auto& p : v.p_T)
    out.emplace_back(
        static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  return out;
}

std::vector<cv::Point2f> Image(const TargetView& v) {
  std::vector<cv::Point2f> out;
  for (const auto& p : v.uv) out.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
  return out;
}

cv::Mat DistMat(const LensDistortion& d) {
  cv::Mat m(1, 5, CV_64F);
  for (int i = 0; i < 5; ++i) m.at<double>(i) = d.Coefficients()[i];
  return m;
}

RigidTransform FromRvecTvec(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R;
  cv::Rodrigues(rvec, R);
  Matrix3d Re;
  Eigen::Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(tvec, te);
  RigidTransform X = RigidTransform::Identity();
  X.linear() = Re;
  X.translation() = te;
  return X;
}

}  // namespace

IntrinsicsResult CalibrateIntrinsics(const std::vector<TargetView>& views,
                                     int width,
                                     int height,
                                     const std::string& source) {
  POVSCAN_THROW_UNLESS(views.size() >= 3,
                       source,
                       "too few views of the target to calibrate a camera: ",
                       views.size(),
                       " found, at least 3 needed (more, at varied tilts, for the distortion)");
  std::vector<std::vector<cv::Point3f>> obj;
  std::vector<std::vector<cv::Point2f>> img;
  for (const auto& v : views) {
    obj.push_back(Object(v));
    img.push_back(Image(v));
  }
  cv::Mat K, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  IntrinsicsResult r;
  r.rms_px = cv::calibrateCamera(
      obj,
      img,
      cv::Size(width, height),
      K,
      dist,
      rvecs,
      tvecs,
      0,
      cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-14));
  cv::cv2eigen(K, r.K);
  const double* d = dist.ptr<double>();
  r.distortion = {d[0], d[1], d[2], d[3], d[4]};
  for (size_t i = 0; i < views.size(); ++i) {
    r.X_CT.push_back(FromRvecTvec(rvecs[i], tvecs[i]));
    std::vector<cv::Point2f> proj;
    cv::projectPoints(obj[i], rvecs[i], tvecs[i], K, dist, proj);
    double ss = 0;
    for (size_t k = 0; k < proj.size(); ++k) {
      const cv::Point2f e = proj[k] - img[i][k];
      ss += e.x * e.x + e.y * e.y;
    }
    r.view_rms_px.push_back(std::sqrt(ss / proj.size()));
  }
  return r;
}

CameraModel ModelOf(const IntrinsicsResult& r, const CameraModel& like) {
  CameraModel c = like;
  c.fx = r.K(0, 0);
  c.fy = r.K(1, 1);
  c.cx = r.K(0, 2);
  c.cy = r.K(1, 2);
  c.distortion = r.distortion;
  c.X_PC = RigidTransform::Identity();
  return c;
}

RigidTransform TargetPose(const CameraModel& c, const TargetView& v) {
  cv::Mat K, rvec, tvec;
  cv::eigen2cv(c.K(), K);
  cv::solvePnP(
      Object(v), Image(v), K, DistMat(c.distortion), rvec, tvec, false, cv::SOLVEPNP_ITERATIVE);
  return FromRvecTvec(rvec, tvec);
}

RigidTransform StereoPose(const CameraModel& cam0,
                          const CameraModel& cam1,
                          const std::vector<TargetView>& views0,
                          const std::vector<TargetView>& views1,
                          double* rms_px) {
  // Per view X_C0C1 = X_C0T X_C1T^-1 from each camera's PnP pose; the mean rotation (the
  // normalised mean of sign-aligned quaternions, Markley et al. 2007, "Averaging quaternions",
  // J. Guid. Control Dyn. 30) and the mean translation.
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  Vector3d t_sum = Vector3d::Zero();
  std::optional<Eigen::Quaterniond> ref;
  std::vector<RigidTransform> X0, X1;
  for (size_t i = 0; i < views0.size(); ++i) {
    X0.push_back(TargetPose(cam0, views0[i]));
    X1.push_back(TargetPose(cam1, views1[i]));
    const RigidTransform X = X0.back() * X1.back().inverse();
    Eigen::Quaterniond q(X.linear());
    if (!ref) ref = q;
    if (q.dot(*ref) < 0) q.coeffs() *= -1;
    q_sum += q.coeffs();
    t_sum += X.translation();
  }
  RigidTransform X_C0C1 = RigidTransform::Identity();
  X_C0C1.linear() = Eigen::Quaterniond(q_sum.normalized()).toRotationMatrix();
  X_C0C1.translation() = t_sum / static_cast<double>(views0.size());
  // The RMS of camera 1's features projected through camera 0's pose and X_C0C1.
  double ss = 0;
  size_t n = 0;
  for (size_t i = 0; i < views1.size(); ++i)
    for (size_t k = 0; k < views1[i].p_T.size(); ++k) {
      const Vector3d p_C1 = X_C0C1.inverse() * (X0[i] * views1[i].p_T[k]);
      ss += (cam1.ProjectCamera(p_C1) - views1[i].uv[k]).squaredNorm();
      ++n;
    }
  *rms_px = n ? std::sqrt(ss / n) : 0;
  return X_C0C1;
}

namespace {

Plane LeastSquaresPlane(const std::vector<Vector3d>& pts) {
  Vector3d c = Vector3d::Zero();
  for (const auto& p : pts) c += p;
  c /= static_cast<double>(pts.size());
  Eigen::MatrixXd A(pts.size(), 3);
  for (size_t i = 0; i < pts.size(); ++i) A.row(static_cast<Eigen::Index>(i)) = pts[i] - c;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeThinV);
  const Vector3d n = svd.matrixV().col(2).normalized();
  return Plane(n, c);
}

}  // namespace

PlaneFit FitPlane(const std::vector<Vector3d>& pts,
                  const PlaneFitParams& params,
                  const std::string& source) {
  POVSCAN_THROW_UNLESS(pts.size() >= 3,
                       source,
                       "too few laser points to fit the laser plane: ",
                       pts.size(),
                       " (is the stripe on the target?)");
  std::mt19937_64 rng(params.seed);
  std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
  size_t best_count = 0;
  Plane best(Vector3d::UnitY(), 0);
  for (int it = 0; it < params.iterations; ++it) {
    const Vector3d &a = pts[pick(rng)], &b = pts[pick(rng)], &c = pts[pick(rng)];
    const Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    const Plane h(n.normalized(), a);
    size_t count = 0;
    for (const auto& p : pts) count += std::abs(h.signedDistance(p)) <= params.inlier_mm;
    if (count > best_count) {
      best_count = count;
      best = h;
    }
  }
  POVSCAN_THROW_UNLESS(best_count >= 3, source, "the laser points hold no plane");
  // Least squares on the consensus set, then once more on the points the refined plane holds.
  PlaneFit fit;
  for (int round = 0; round < 2; ++round) {
    std::vector<Vector3d> in;
    for (const auto& p : pts)
      if (std::abs(best.signedDistance(p)) <= params.inlier_mm) in.push_back(p);
    if (in.size() < 3) break;
    best = LeastSquaresPlane(in);
    double ss = 0;
    for (const auto& p : in) ss += best.signedDistance(p) * best.signedDistance(p);
    fit.inliers = in.size();
    fit.rms_mm = std::sqrt(ss / in.size());
  }
  fit.plane = best;
  return fit;
}

std::vector<Vector3d> StripeOnTarget(const CameraModel& camera,
                                     const std::vector<Eigen::Vector2d>& samples,
                                     const RigidTransform& X_CT) {
  const Vector3d n = X_CT.linear().col(2), o = X_CT.translation();
  std::vector<Vector3d> out;
  for (const auto& s : samples) {
    const Vector3d d = camera.RayCamera(s.x(), s.y());
    const double along = n.dot(d);
    if (!(std::abs(along) > 1e-9)) continue;
    const double t = n.dot(o) / along;
    if (t > 0) out.push_back(t * d);
  }
  return out;
}

const char* HandEyeMethodName(HandEyeMethod m) {
  switch (m) {
    case HandEyeMethod::kTsai:
      return "tsai";
    case HandEyeMethod::kPark:
      return "park";
    case HandEyeMethod::kHoraud:
      return "horaud";
    case HandEyeMethod::kAndreff:
      return "andreff";
    case HandEyeMethod::kDaniilidis:
      return "daniilidis";
  }
  return "?";
}

std::optional<RigidTransform> SolveHandEye(const std::vector<RigidTransform>& X_BF,
                                           const std::vector<RigidTransform>& X_CT,
                                           HandEyeMethod method,
                                           const std::string& source) {
  POVSCAN_THROW_UNLESS(X_BF.size() >= 3 && X_BF.size() == X_CT.size(),
                       source,
                       "too few robot stations for hand-eye calibration: ",
                       std::min(X_BF.size(), X_CT.size()),
                       ", at least 3 needed (with rotations about different axes)");
  std::vector<cv::Mat> R_g2b, t_g2b, R_t2c, t_t2c;
  for (size_t i = 0; i < X_BF.size(); ++i) {
    cv::Mat R, t;
    cv::eigen2cv(Matrix3d(X_BF[i].linear()), R);
    cv::eigen2cv(Vector3d(X_BF[i].translation()), t);
    R_g2b.push_back(R);
    t_g2b.push_back(t);
    cv::Mat R2, t2;
    cv::eigen2cv(Matrix3d(X_CT[i].linear()), R2);
    cv::eigen2cv(Vector3d(X_CT[i].translation()), t2);
    R_t2c.push_back(R2);
    t_t2c.push_back(t2);
  }
  cv::Mat R, t;
  try {
    cv::calibrateHandEye(R_g2b,
                         t_g2b,
                         R_t2c,
                         t_t2c,
                         R,
                         t,
                         static_cast<cv::HandEyeCalibrationMethod>(static_cast<int>(method)));
  } catch (const cv::Exception&) {
    return std::nullopt;  // e.g. "Rotation normalization issue" on near-degenerate motions
  }
  Matrix3d Re;
  Vector3d te;
  cv::cv2eigen(R, Re);
  cv::cv2eigen(t, te);
  RigidTransform X = RigidTransform::Identity();
  X.linear() = Re;
  X.translation() = te;
  return X;
}

double AngleBetweenDeg(const Matrix3d& a, const Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle() * 180.0 / M_PI;
}

RigidTransform ProbeFrameFromPlane(const Plane& plane_C0, const RigidTransform& X_PC0) {
  Plane h = plane_C0;
  h.transform(X_PC0.linear(), Eigen::Isometry);
  h.offset() -= h.normal().dot(X_PC0.translation());
  if (h.normal().y() < 0) h = Plane(-h.normal(), -h.offset());
  const Vector3d foot = -h.offset() * h.normal();
  const Eigen::Matrix3d R =
      Eigen::Quaterniond::FromTwoVectors(h.normal(), Vector3d::UnitY()).toRotationMatrix();
  RigidTransform f = RigidTransform::Identity();
  f.linear() = R;
  f.translation() = -R * foot;
  return f * X_PC0;
}

}  // namespace povscan::calib
