#include "calib/robot_bundle.h"

#include <Eigen/Dense>
#include <cmath>

#include "core/error.h"

namespace povscan::calib {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::VectorXd;

namespace {

constexpr int kIntrinsics = 9;  // fx fy cx cy k1 k2 p1 p2 k3

// The unknowns at the current linearisation point; the solver's parameters are increments to it.
struct State {
  std::vector<CameraModel> cameras;
  RigidTransform X_FC0;
  std::vector<RigidTransform> X_C0C;
  RigidTransform X_BT;
};

double* IntrinsicSlot(CameraModel& c, int i) {
  double* slots[kIntrinsics] = {&c.fx,
                                &c.fy,
                                &c.cx,
                                &c.cy,
                                &c.distortion.k1,
                                &c.distortion.k2,
                                &c.distortion.p1,
                                &c.distortion.p2,
                                &c.distortion.k3};
  return slots[i];
}

// The pose X moved by (w, dt): rotation R Exp(w), translation t + dt.
RigidTransform Moved(const RigidTransform& X, const double* d) {
  RigidTransform out = X;
  const Vector3d w(d[0], d[1], d[2]);
  if (w.norm() > 0) out.linear() = X.linear() * Eigen::AngleAxisd(w.norm(), w.normalized());
  out.translation() += Vector3d(d[3], d[4], d[5]);
  return out;
}

class Bundle {
 public:
  Bundle(const RobotBundleProblem& p, const RobotBundleParams& params) : p_(p) {
    const size_t n_cam = p.cameras.size();
    if (params.refine_intrinsics)
      for (size_t k = 0; k < n_cam; ++k)
        for (int i = 0; i < kIntrinsics; ++i)
          if (!(params.fix_k3 && i == 8)) {
            intrinsic_.push_back({k, i});
            step_.push_back(i < 4 ? 1e-3 : 1e-6);
          }
    // Poses: X_FC0, then X_C0Ck for k >= 1, then X_BT; six increments each.
    for (size_t pose = 0; pose < n_cam + 1; ++pose)
      for (int i = 0; i < 6; ++i) step_.push_back(i < 3 ? 1e-7 : 1e-5);
  }

  size_t Unknowns() const { return step_.size(); }
  double Step(size_t j) const { return step_[j]; }

  State Apply(const State& s, const VectorXd& d) const {
    State out = s;
    size_t j = 0;
    for (const auto& [k, i] : intrinsic_) *IntrinsicSlot(out.cameras[k], i) += d[j++];
    out.X_FC0 = Moved(s.X_FC0, &d[j]);
    j += 6;
    for (size_t k = 1; k < s.cameras.size(); ++k, j += 6) out.X_C0C[k] = Moved(s.X_C0C[k], &d[j]);
    out.X_BT = Moved(s.X_BT, &d[j]);
    return out;
  }

  // Reprojection residuals (u, v) of every feature of every view, in a fixed order.
  VectorXd Residuals(const State& s) const {
    std::vector<double> r;
    for (size_t k = 0; k < s.cameras.size(); ++k) {
      const RigidTransform X_CF = (s.X_FC0 * s.X_C0C[k]).inverse();
      for (size_t i = 0; i < p_.X_BF.size(); ++i) {
        const auto& v = p_.views[k][i];
        if (!v) continue;
        const RigidTransform X_CT = X_CF * p_.X_BF[i].inverse() * s.X_BT;
        for (size_t f = 0; f < v->p_T.size(); ++f) {
          const Vector3d p_C = X_CT * v->p_T[f];
          const Eigen::Vector2d e =
              p_C.z() > 0 ? Eigen::Vector2d(s.cameras[k].ProjectCamera(p_C) - v->uv[f])
                          : Eigen::Vector2d(1e3, 1e3);
          r.push_back(e.x());
          r.push_back(e.y());
        }
      }
    }
    return Eigen::Map<VectorXd>(r.data(), static_cast<Eigen::Index>(r.size()));
  }

  Eigen::MatrixXd Jacobian(const State& s, Eigen::Index rows) const {
    Eigen::MatrixXd J(rows, static_cast<Eigen::Index>(Unknowns()));
    VectorXd d = VectorXd::Zero(static_cast<Eigen::Index>(Unknowns()));
    for (size_t j = 0; j < Unknowns(); ++j) {
      d[j] = step_[j];
      const VectorXd plus = Residuals(Apply(s, d));
      d[j] = -step_[j];
      const VectorXd minus = Residuals(Apply(s, d));
      d[j] = 0;
      J.col(static_cast<Eigen::Index>(j)) = (plus - minus) / (2 * step_[j]);
    }
    return J;
  }

 private:
  const RobotBundleProblem& p_;
  std::vector<std::pair<size_t, int>> intrinsic_;  // (camera, slot) of each free intrinsic
  std::vector<double> step_;                       // central-difference step per unknown
};

}  // namespace

RigidTransform RobotBundleResult::TargetInCamera(size_t k, const RigidTransform& X_BF) const {
  return (X_FC0 * X_C0C.at(k)).inverse() * X_BF.inverse() * X_BT;
}

RobotBundleResult RefineWithRobotPoses(const RobotBundleProblem& p,
                                       const RobotBundleParams& params,
                                       const std::string& source) {
  const size_t n_cam = p.cameras.size();
  POVSCAN_THROW_UNLESS(n_cam >= 1 && p.views.size() == n_cam && p.X_C0C.size() == n_cam,
                       source,
                       "the robot-pose refinement needs one list of views and one camera pose per "
                       "camera");
  Bundle b(p, params);
  State s{p.cameras, p.X_FC0, p.X_C0C, p.X_BT};
  if (params.refine_intrinsics && params.fix_k3)
    for (auto& c : s.cameras) c.distortion.k3 = 0;
  VectorXd r = b.Residuals(s);
  POVSCAN_THROW_UNLESS(r.size() > static_cast<Eigen::Index>(b.Unknowns()),
                       source,
                       "too few target detections for the robot-pose refinement: ",
                       r.size() / 2,
                       " features for ",
                       b.Unknowns(),
                       " unknowns");
  double cost = r.squaredNorm(), lambda = 1e-3;
  RobotBundleResult out;
  for (out.iterations = 0; out.iterations < params.max_iterations; ++out.iterations) {
    const Eigen::MatrixXd J = b.Jacobian(s, r.size());
    const Eigen::MatrixXd A = J.transpose() * J;
    const VectorXd g = J.transpose() * r;
    bool improved = false;
    while (lambda < 1e12 && !improved) {
      Eigen::MatrixXd M = A;
      M.diagonal() += lambda * A.diagonal().cwiseMax(1e-12);
      const VectorXd d = M.ldlt().solve(-g);
      const State next = b.Apply(s, d);
      const VectorXd r_next = b.Residuals(next);
      if (r_next.squaredNorm() < cost) {
        improved = true;
        const double gain = cost - r_next.squaredNorm();
        s = next;
        r = r_next;
        cost = r.squaredNorm();
        lambda = std::max(1e-12, lambda / 10);
        if (gain <= 1e-14 * cost) lambda = 1e12;  // converged
      } else {
        lambda *= 10;
      }
    }
    if (!improved || lambda >= 1e12) break;
  }
  out.cameras = s.cameras;
  out.X_FC0 = s.X_FC0;
  out.X_C0C = s.X_C0C;
  out.X_BT = s.X_BT;
  // RMS per camera over its own residuals (same order as Residuals).
  Eigen::Index at = 0;
  for (size_t k = 0; k < n_cam; ++k) {
    double ss = 0;
    size_t n = 0;
    for (size_t i = 0; i < p.X_BF.size(); ++i)
      if (p.views[k][i])
        for (size_t f = 0; f < p.views[k][i]->p_T.size(); ++f, ++n, at += 2)
          ss += r[at] * r[at] + r[at + 1] * r[at + 1];
    out.rms_px.push_back(n ? std::sqrt(ss / static_cast<double>(n)) : 0);
  }
  return out;
}

}  // namespace povscan::calib
