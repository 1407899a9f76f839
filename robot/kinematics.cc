#include "robot/kinematics.h"

#include <cmath>

#include "core/error.h"

namespace povscan::robot {

using Eigen::Matrix3d;
using Eigen::Vector3d;

ArmModel ArmByName(const std::string& name, const std::string& source) {
  ArmModel m;
  m.name = name;
  m.a1 = 75;
  m.d1 = 335;
  m.a3 = 90;
  m.d6 = 80;
  m.lower = {-170, -190, -29, -190, -120, -360};
  m.upper = {170, 45, 256, 190, 120, 360};
  if (name == "viper_s650") {
    m.a2 = 270;
    m.d4 = 295;
  } else if (name == "viper_s850") {
    m.a2 = 365;
    m.d4 = 405;
  } else {
    throw Error(source, Str("unknown robot model '", name, "'; expected viper_s650 | viper_s850"));
  }
  return m;
}

namespace {

constexpr double kShoulderSingularMm = 1.0;  // wrist centre this close to joint 1's axis

Matrix3d Rz(double rad) { return Eigen::AngleAxisd(rad, Vector3d::UnitZ()).toRotationMatrix(); }
Matrix3d Ry(double rad) { return Eigen::AngleAxisd(rad, Vector3d::UnitY()).toRotationMatrix(); }

double Wrap180(double deg) {
  deg = std::fmod(deg, 360.0);
  if (deg > 180) deg -= 360;
  if (deg <= -180) deg += 360;
  return deg;
}

// Brings q into [lo, hi] by adding multiples of 360 if possible, preferring the value nearest 0.
bool IntoLimits(double* q, double lo, double hi) {
  double best = *q;
  bool found = false;
  for (int k = -2; k <= 2; ++k) {
    const double v = *q + 360.0 * k;
    if (v >= lo - 1e-9 && v <= hi + 1e-9 && (!found || std::abs(v) < std::abs(best))) {
      best = v;
      found = true;
    }
  }
  *q = best;
  return found;
}

}  // namespace

std::string Branch::Name() const {
  return Str(front ? "front" : "back",
             "/",
             elbow_up ? "elbow-up" : "elbow-down",
             "/",
             wrist_flip ? "flip" : "noflip");
}

RigidTransform ForwardKinematics(const ArmModel& a, const Joints& qd) {
  Joints q;
  for (int i = 0; i < 6; ++i) q[i] = DegToRad(qd[i]);
  const Matrix3d R1 = Rz(q[0]);
  const Vector3d W = R1 * (Vector3d(a.a1, 0, a.d1) + Ry(q[1]) * Vector3d(a.a2, 0, 0) +
                           Ry(q[1] + q[2]) * Vector3d(-a.a3, 0, a.d4));
  RigidTransform X = RigidTransform::Identity();
  X.linear() = R1 * Ry(q[1] + q[2]) * Rz(q[3]) * Ry(q[4]) * Rz(q[5]);
  X.translation() = W + a.d6 * X.linear().col(2);
  return X;
}

std::vector<IkSolution> InverseKinematics(const ArmModel& a,
                                          const RigidTransform& X,
                                          double margin_deg) {
  std::vector<IkSolution> out;
  const Matrix3d& R = X.linear();
  const Vector3d W = X.translation() - a.d6 * R.col(2);
  const double rho = std::hypot(W.x(), W.y());
  const double L3 = std::hypot(a.a3, a.d4), beta = std::atan2(a.a3, a.d4);
  const double margin = DegToRad(margin_deg);
  for (bool front : {true, false}) {
    // On joint 1's axis q1 is free: keep 0 (and 180 for the back branch).
    const double q1 =
        rho < 1e-9 ? (front ? 0.0 : M_PI) : std::atan2(W.y(), W.x()) + (front ? 0 : M_PI);
    const double r = front ? rho : -rho;
    const double dr = r - a.a1, dz = W.z() - a.d1;
    const double k = (dr * dr + dz * dz - a.a2 * a.a2 - L3 * L3) / (2 * a.a2 * L3);
    if (std::abs(k) > 1 + 1e-12) continue;  // out of reach on this side
    const double g0 = std::asin(std::clamp(k, -1.0, 1.0));
    for (bool elbow_up : {true, false}) {
      // sin(q3 - beta) = k: the two elbows.
      const double gamma = elbow_up ? g0 : M_PI - g0;
      const double q3 = gamma + beta;
      const double A = a.a2 + L3 * std::sin(gamma), B = L3 * std::cos(gamma);
      const double q2 = std::atan2(B * dr - A * dz, A * dr + B * dz);
      // Wrist: R_36 = (Rz(q1) Ry(q2 + q3))^T R = Rz(q4) Ry(q5) Rz(q6).
      const Matrix3d R36 = (Rz(q1) * Ry(q2 + q3)).transpose() * R;
      const double s5 = std::hypot(R36(0, 2), R36(1, 2));
      const bool wrist_singular = std::abs(std::atan2(s5, R36(2, 2))) < margin ||
                                  std::abs(std::atan2(s5, -R36(2, 2))) < margin;
      for (bool flip : {false, true}) {
        double q4, q5, q6;
        if (s5 < 1e-12) {
          // q4 and q6 share one axis: put the whole rotation in q6.
          q4 = 0;
          q5 = R36(2, 2) > 0 ? 0 : M_PI;
          q6 = R36(2, 2) > 0 ? std::atan2(R36(1, 0), R36(0, 0)) : std::atan2(-R36(1, 0), R36(1, 1));
          if (flip) continue;  // the mirror solution is the same
        } else {
          q5 = std::atan2(s5, R36(2, 2));
          q4 = std::atan2(R36(1, 2), R36(0, 2));
          q6 = std::atan2(R36(2, 1), -R36(2, 0));
          if (flip) {
            q5 = -q5;
            q4 += M_PI;
            q6 += M_PI;
          }
        }
        IkSolution s;
        s.q = {Wrap180(RadToDeg(q1)),
               Wrap180(RadToDeg(q2)),
               Wrap180(RadToDeg(q3)),
               Wrap180(RadToDeg(q4)),
               Wrap180(RadToDeg(q5)),
               Wrap180(RadToDeg(q6))};
        s.within_limits = true;
        for (int i = 0; i < 6; ++i) s.within_limits &= IntoLimits(&s.q[i], a.lower[i], a.upper[i]);
        s.branch = {front, elbow_up, flip};
        s.singular.shoulder = rho < kShoulderSingularMm;
        s.singular.elbow = std::sqrt(std::max(0.0, 1 - k * k)) < std::sin(margin);
        s.singular.wrist = wrist_singular;
        out.push_back(s);
      }
    }
  }
  return out;
}

bool NearestSolution(const std::vector<IkSolution>& sols,
                     const Joints& prev,
                     const Branch* branch,
                     IkSolution* out) {
  double best = 1e300;
  for (const auto& s : sols) {
    if (!s.within_limits) continue;
    if (branch && (s.branch.front != branch->front || s.branch.elbow_up != branch->elbow_up ||
                   s.branch.wrist_flip != branch->wrist_flip))
      continue;
    double d = 0;
    for (int i = 0; i < 6; ++i) d = std::max(d, std::abs(s.q[i] - prev[i]));
    if (d < best) {
      best = d;
      *out = s;
    }
  }
  return best < 1e300;
}

}  // namespace povscan::robot
