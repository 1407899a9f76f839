#include "calib/sheet_of_light.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include "core/error.h"

namespace povscan::calib {

using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::VectorXd;

const EnumNames<SheetOfLightIntrinsics>& SheetOfLightIntrinsicsNames() {
  static const EnumNames<SheetOfLightIntrinsics> names = {
      {"fixed", SheetOfLightIntrinsics::kFixed}, {"focal", SheetOfLightIntrinsics::kFocal}};
  return names;
}

bool TriangulateSample(const SheetOfLightState& s,
                       int k,
                       const RigidTransform& X_WF,
                       const Vector2d& uv,
                       Vector3d* p_W) {
  // The plane in camera k: n0 . (R p + t) + d0 = 0 with X_C0Ck = (R, t).
  const RigidTransform X_C0Ck = s.X_FC[0].inverse() * s.X_FC[k];
  const Vector3d n = X_C0Ck.linear().transpose() * s.plane_C0.normal();
  const double d = s.plane_C0.offset() + s.plane_C0.normal().dot(X_C0Ck.translation());
  const Vector3d r = s.cameras[k].RayCamera(uv.x(), uv.y());
  const double along = n.dot(r);
  if (!(std::abs(along) > 1e-12)) return false;
  const double t = -d / along;
  if (t <= 0) return false;
  *p_W = X_WF * s.X_FC[k] * (t * r);
  return true;
}

namespace {

// A target face: a convex polygon (the coplanar triangles of one solid's side merged), its
// vertices counter-clockwise about its outward normal n, and its plane n . p + d = 0.
struct Face {
  std::vector<Vector3d> v;
  Vector3d n;
  double d{0};
};

Face PolygonOf(std::vector<Vector3d> pts, const Vector3d& n) {
  std::vector<Vector3d> unique;
  for (const auto& p : pts)
    if (std::none_of(unique.begin(), unique.end(), [&](auto& q) { return (q - p).norm() < 1e-9; }))
      unique.push_back(p);
  Vector3d c = Vector3d::Zero();
  for (const auto& p : unique) c += p / static_cast<double>(unique.size());
  const Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  std::sort(unique.begin(), unique.end(), [&](const Vector3d& a, const Vector3d& b) {
    return std::atan2(e2.dot(a - c), e1.dot(a - c)) < std::atan2(e2.dot(b - c), e1.dot(b - c));
  });
  return {unique, n, -n.dot(c)};
}

// Consecutive coplanar triangles (a mesh's quads, as MakeBoxMesh writes them) become one face.
std::vector<Face> Faces(const std::vector<std::array<Vector3d, 3>>& tris) {
  std::vector<Face> out;
  for (size_t i = 0; i < tris.size(); ++i) {
    const auto& t = tris[i];
    const Vector3d n = (t[1] - t[0]).cross(t[2] - t[0]);
    if (n.norm() < 1e-12) continue;
    std::vector<Vector3d> pts(t.begin(), t.end());
    if (i + 1 < tris.size()) {
      const auto& u = tris[i + 1];
      const Vector3d m = (u[1] - u[0]).cross(u[2] - u[0]);
      if (m.norm() > 1e-12 && m.normalized().dot(n.normalized()) > 1 - 1e-12 &&
          std::abs(n.normalized().dot(u[0] - t[0])) < 1e-9) {
        pts.insert(pts.end(), u.begin(), u.end());
        ++i;
      }
    }
    out.push_back(PolygonOf(pts, n.normalized()));
  }
  return out;
}

// Distance of the foot of p on f's plane from f's boundary, negative when outside.
double InsideBy(const Face& f, const Vector3d& p) {
  const Vector3d q = p - f.n * (f.n.dot(p) + f.d);
  double inside = 1e300;
  for (size_t i = 0; i < f.v.size(); ++i) {
    const Vector3d e = f.v[(i + 1) % f.v.size()] - f.v[i];
    inside = std::min(inside, f.n.cross(e).normalized().dot(q - f.v[i]));
  }
  return inside;
}

// The Euclidean distance from p to the face (polygon).
double DistanceTo(const Face& f, const Vector3d& p) {
  const double h = std::abs(f.n.dot(p) + f.d);
  if (InsideBy(f, p) >= 0) return h;
  double best = 1e300;
  for (size_t i = 0; i < f.v.size(); ++i) {
    const Vector3d a = f.v[i], e = f.v[(i + 1) % f.v.size()] - a;
    const double t = std::clamp(e.dot(p - a) / e.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (a + t * e - p).norm());
  }
  return best;
}

// The face p is assigned to, or -1: the nearest face, if p is within outlier_mm of it, its foot
// inside it, and every face of another plane at least edge_mm further (near an edge or a concave
// corner the stripe mixes two faces and the assignment is ambiguous).
int Assign(const std::vector<Face>& faces, const Vector3d& p, const SheetOfLightParams& prm) {
  std::vector<double> dist(faces.size());
  int best = -1;
  for (size_t i = 0; i < faces.size(); ++i) {
    dist[i] = DistanceTo(faces[i], p);
    if (best < 0 || dist[i] < dist[best]) best = static_cast<int>(i);
  }
  if (best < 0 || dist[best] > prm.outlier_mm || InsideBy(faces[best], p) < 0) return -1;
  for (size_t i = 0; i < faces.size(); ++i) {
    const bool coplanar =
        faces[i].n.dot(faces[best].n) > 1 - 1e-9 && std::abs(faces[i].d - faces[best].d) < 1e-6;
    if (!coplanar && dist[i] < dist[best] + prm.edge_mm) return -1;
  }
  return best;
}

struct Sample {
  int profile{0}, face{0};
  Vector2d uv;
};

constexpr int kPose = 6;
int IntrinsicsPerCamera(SheetOfLightIntrinsics m) {
  return m == SheetOfLightIntrinsics::kFixed ? 0 : 2;
}

// The state at x: increments to `start` (rotation vectors in rad, mm, px, the plane's normal
// turned about two axes perpendicular to it).
SheetOfLightState Apply(const SheetOfLightState& s0, const VectorXd& x, SheetOfLightIntrinsics m) {
  SheetOfLightState s = s0;
  const size_t n_cam = s.cameras.size();
  Eigen::Index j = 0;
  for (size_t k = 0; k < n_cam; ++k, j += kPose) {
    const Vector3d w = x.segment<3>(j);
    if (w.norm() > 0)
      s.X_FC[k].linear() =
          s0.X_FC[k].linear() * Eigen::AngleAxisd(w.norm(), w.normalized()).matrix();
    s.X_FC[k].translation() = s0.X_FC[k].translation() + x.segment<3>(j + 3);
  }
  const Vector3d n0 = s0.plane_C0.normal();
  const Vector3d e1 = n0.unitOrthogonal(), e2 = n0.cross(e1);
  s.plane_C0 =
      Plane((n0 + x[j] * e1 + x[j + 1] * e2).normalized(), s0.plane_C0.offset() + x[j + 2]);
  j += 3;
  for (size_t k = 0; k < n_cam && m != SheetOfLightIntrinsics::kFixed; ++k) {
    s.cameras[k].fx = s0.cameras[k].fx + x[j++];
    s.cameras[k].fy = s0.cameras[k].fy + x[j++];
  }
  return s;
}

// The signed point-to-face distances of the assigned samples, in Eigen's functor form.
struct Residuals {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = VectorXd;
  using ValueType = VectorXd;
  using JacobianType = Eigen::MatrixXd;

  const std::vector<SheetOfLightProfile>* profiles;
  const std::vector<Face>* faces;
  const std::vector<Sample>* samples;
  const SheetOfLightState* start;
  SheetOfLightIntrinsics mode;
  int unknowns;

  int inputs() const { return unknowns; }
  int values() const { return static_cast<int>(samples->size()); }
  int operator()(const VectorXd& x, VectorXd& r) const {
    const SheetOfLightState s = Apply(*start, x, mode);
    for (size_t i = 0; i < samples->size(); ++i) {
      const Sample& q = (*samples)[i];
      const SheetOfLightProfile& p = (*profiles)[q.profile];
      const Face& f = (*faces)[q.face];
      Vector3d p_W;
      r[static_cast<Eigen::Index>(i)] =
          TriangulateSample(s, p.camera, p.X_WF, q.uv, &p_W) ? f.n.dot(p_W) + f.d : 10.0;
    }
    return 0;
  }
};

std::vector<Sample> AssignAll(const std::vector<SheetOfLightProfile>& profiles,
                              const std::vector<Face>& faces,
                              const SheetOfLightState& s,
                              const SheetOfLightParams& prm) {
  std::vector<Sample> out;
  for (size_t i = 0; i < profiles.size(); ++i)
    for (const Vector2d& uv : profiles[i].uv) {
      Vector3d p_W;
      if (!TriangulateSample(s, profiles[i].camera, profiles[i].X_WF, uv, &p_W)) continue;
      const int f = Assign(faces, p_W, prm);
      if (f >= 0) out.push_back({static_cast<int>(i), f, uv});
    }
  return out;
}

// Throws Error at `source` when the Jacobian at x has (nearly) dependent columns after scaling
// each to unit length: the samples do not determine every unknown.
void CheckConditioned(const Residuals& f, const VectorXd& x, const std::string& source) {
  Eigen::NumericalDiff<Residuals, Eigen::Central> nd(f);
  Eigen::MatrixXd J(f.values(), f.inputs());
  nd.df(x, J);
  for (Eigen::Index c = 0; c < J.cols(); ++c) {
    const double norm = J.col(c).norm();
    POVSCAN_THROW_UNLESS(norm > 0,
                         source,
                         "degenerate target geometry: unknown ",
                         c,
                         " of the sheet-of-light calibration does not move any sample");
    J.col(c) /= norm;
  }
  const VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues();
  POVSCAN_THROW_UNLESS(sv[sv.size() - 1] > 1e-6 * sv[0],
                       source,
                       "degenerate target geometry: the stripe samples do not determine the laser "
                       "plane and the camera poses (condition ",
                       sv[0] / sv[sv.size() - 1],
                       "); the scan must cross the ramp and the pyramid");
}

}  // namespace

namespace {

// Throws Error at `source` unless `samples` holds `needed` samples, a fair share per camera.
void CheckSamples(const std::vector<Sample>& samples,
                  const std::vector<SheetOfLightProfile>& profiles,
                  size_t cameras,
                  size_t needed,
                  size_t offered,
                  const std::string& source) {
  const auto& next = samples;
  POVSCAN_THROW_UNLESS(next.size() >= needed,
                       source,
                       "too few stripe samples on the target's faces: ",
                       next.size(),
                       " of ",
                       offered,
                       " (at least ",
                       needed,
                       " needed; is the target in view, and within outlier_mm of its place?)");
  std::vector<size_t> per_camera(cameras, 0);
  for (const Sample& q : next) ++per_camera[profiles[q.profile].camera];
  for (size_t k = 0; k < per_camera.size(); ++k)
    POVSCAN_THROW_UNLESS(per_camera[k] >= needed / per_camera.size(),
                         source,
                         "too few stripe samples of camera ",
                         k,
                         " on the target's faces: ",
                         per_camera[k],
                         " (the target out of its view, or the start too far off for ",
                         "start_outlier_mm)");
}

// Rounds of assignment and Levenberg-Marquardt with `mode`'s unknowns from `s` until the
// assignment repeats (at most prm.rounds); returns the last assignment, counts rounds in `rounds`.
std::vector<Sample> Refine(const std::vector<SheetOfLightProfile>& profiles,
                           const std::vector<Face>& faces,
                           const SheetOfLightParams& prm,
                           SheetOfLightIntrinsics mode,
                           const std::string& source,
                           SheetOfLightState* s,
                           int* rounds) {
  size_t offered = 0;
  for (const auto& p : profiles) offered += p.uv.size();
  const int unknowns =
      static_cast<int>((kPose + IntrinsicsPerCamera(mode)) * s->cameras.size() + 3);
  const size_t needed = std::max<size_t>(prm.min_samples, unknowns + 1);
  std::vector<Sample> samples;
  SheetOfLightParams gate = prm;  // the outlier gate: start_outlier_mm, halved each round
  gate.outlier_mm = std::max(prm.outlier_mm, prm.start_outlier_mm);
  for (int round = 1; round <= prm.rounds; ++round, ++*rounds) {
    std::vector<Sample> next = AssignAll(profiles, faces, *s, gate);
    const bool final_gate = gate.outlier_mm <= prm.outlier_mm;
    gate.outlier_mm = std::max(prm.outlier_mm, gate.outlier_mm / 2);
    CheckSamples(next, profiles, s->cameras.size(), needed, offered, source);
    const bool same = final_gate && next.size() == samples.size() &&
                      std::equal(next.begin(), next.end(), samples.begin(), [](auto& a, auto& b) {
                        return a.profile == b.profile && a.face == b.face && a.uv == b.uv;
                      });
    samples = std::move(next);
    const Residuals f{&profiles, &faces, &samples, s, mode, unknowns};
    VectorXd x = VectorXd::Zero(unknowns);
    if (round == 1 || same || round == prm.rounds) CheckConditioned(f, x, source);
    if (same) break;
    Eigen::NumericalDiff<Residuals, Eigen::Central> nd(f);
    Eigen::LevenbergMarquardt<Eigen::NumericalDiff<Residuals, Eigen::Central>> lm(nd);
    lm.parameters.maxfev = prm.max_evaluations;
    lm.parameters.xtol = 1e-14;
    lm.parameters.ftol = 1e-14;
    lm.minimize(x);
    *s = Apply(*s, x, mode);
  }
  return samples;
}

}  // namespace

SheetOfLightResult CalibrateSheetOfLight(const std::vector<SheetOfLightProfile>& profiles,
                                         const std::vector<std::array<Vector3d, 3>>& triangles_W,
                                         const SheetOfLightState& start,
                                         const SheetOfLightParams& prm,
                                         const std::string& source) {
  const size_t n_cam = start.cameras.size();
  POVSCAN_THROW_UNLESS(n_cam >= 1 && start.X_FC.size() == n_cam,
                       source,
                       "the sheet-of-light calibration needs one flange pose per camera");
  for (const auto& p : profiles)
    POVSCAN_THROW_UNLESS(p.camera >= 0 && p.camera < static_cast<int>(n_cam),
                         source,
                         "a profile of camera ",
                         p.camera,
                         " the probe does not have");
  const std::vector<Face> faces = Faces(triangles_W);
  SheetOfLightResult out;
  for (const auto& p : profiles) out.offered += p.uv.size();
  // The poses and the plane first, then with the intrinsics from there: from a start 0.5 mm and
  // 0.5 deg off, the intrinsics freed at once were measured to run away (fx to 2-13 x).
  SheetOfLightState s = start;
  std::vector<Sample> samples =
      Refine(profiles, faces, prm, SheetOfLightIntrinsics::kFixed, source, &s, &out.rounds);
  if (prm.intrinsics != SheetOfLightIntrinsics::kFixed)
    samples = Refine(profiles, faces, prm, prm.intrinsics, source, &s, &out.rounds);
  out.estimate = s;
  out.samples = samples.size();
  std::vector<double> ss(n_cam, 0);
  std::vector<size_t> n(n_cam, 0);
  for (const Sample& q : samples) {
    const auto& p = profiles[q.profile];
    Vector3d p_W;
    const double r = TriangulateSample(s, p.camera, p.X_WF, q.uv, &p_W)
                         ? faces[q.face].n.dot(p_W) + faces[q.face].d
                         : 10.0;
    ss[p.camera] += r * r;
    ++n[p.camera];
  }
  double total = 0;
  for (size_t k = 0; k < n_cam; ++k) {
    total += ss[k];
    out.camera_rms_mm.push_back(n[k] ? std::sqrt(ss[k] / n[k]) : 0);
  }
  out.rms_mm = std::sqrt(total / std::max<size_t>(1, samples.size()));
  return out;
}

}  // namespace povscan::calib
