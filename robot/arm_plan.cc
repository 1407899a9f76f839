#include "robot/arm_plan.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <optional>
#include <sstream>

#include "core/error.h"
#include "core/scene.h"

namespace povscan::robot {

RobotPlacement LoadRobotPlacement(const YamlNode& node) {
  RobotPlacement r;
  YamlMap m(node);
  const YamlNode model = m.Need("model");
  r.arm = ArmByName(model.AsString(), model.Source());
  if (auto p = m.Maybe("pose")) r.X_WB = ReadPose(*p);
  m.Get("singularity_margin_deg", &r.singularity_margin_deg, Between(0, 45));
  m.Get("clearance_mm", &r.clearance_mm, NonNegative());
  m.Finish();
  return r;
}

namespace {

const Joints kReady = {0, -90, 180, 0, 0, 0};  // Adept's READY posture: arm up, forearm forward

std::string Why(const std::vector<IkSolution>& sols, const ArmModel& arm) {
  if (sols.empty()) return "out of reach";
  for (const auto& s : sols) {
    if (s.within_limits) continue;
    for (int i = 0; i < 6; ++i) {
      double q = s.q[i];
      if (q < arm.lower[i] || q > arm.upper[i])
        return Str("outside the joint limits (",
                   s.branch.Name(),
                   ": J",
                   i + 1,
                   " = ",
                   q,
                   " deg, limits [",
                   arm.lower[i],
                   ", ",
                   arm.upper[i],
                   "])");
    }
  }
  return "outside the joint limits";
}

}  // namespace

ArmPlan PlanArm(const RobotPlacement& robot, const RigidTransform& X_FP, const ScanPlan& plan) {
  ArmPlan out;
  const ArmModel& arm = robot.arm;
  const RigidTransform X_BW = robot.X_WB.inverse(), X_PF = X_FP.inverse();
  out.tool_transform = ToVPlus(X_FP);
  const size_t n = plan.frames.size();
  std::vector<RigidTransform> X_BF(n);
  std::vector<std::vector<IkSolution>> sols(n);
  for (size_t i = 0; i < n; ++i) {
    X_BF[i] = X_BW * plan.frames[i].X_WP * X_PF;
    sols[i] = InverseKinematics(arm, X_BF[i], robot.singularity_margin_deg);
  }
  auto where = [&](size_t i) {
    const ScanFrame& f = plan.frames[i];
    return Str("frame ",
               f.index,
               " (pass ",
               f.pass,
               ", t = ",
               f.time_s,
               " s, flange at ",
               FormatVPlus(ToVPlus(X_BF[i]), 1),
               " in the robot base)");
  };
  // Follows frames [b, e) on `branch` from `prev`: their solutions, or the error at the first
  // frame that cannot stay on it.
  auto follow = [&](size_t b,
                    size_t e,
                    const Branch& branch,
                    Joints prev,
                    std::vector<IkSolution>* path) -> std::optional<Error> {
    path->clear();
    for (size_t i = b; i < e; ++i) {
      IkSolution s;
      if (!NearestSolution(sols[i], prev, &branch, &s))
        return Error(
            where(i),
            Str("cannot stay on branch ", branch.Name(), " within the pass: ", Why(sols[i], arm)));
      if (s.singular.Any())
        return Error(where(i),
                     Str("within ",
                         robot.singularity_margin_deg,
                         " deg of a ",
                         s.singular.wrist   ? "wrist"
                         : s.singular.elbow ? "elbow"
                                            : "shoulder",
                         " singularity"));
      path->push_back(s);
      prev = s.q;
    }
    return std::nullopt;
  };
  Joints prev = kReady;
  for (size_t b = 0; b < n;) {
    size_t e = b;
    while (e < n && plan.frames[e].pass == plan.frames[b].pass) ++e;
    // A pass keeps one branch throughout. Of the branches the arm could take at its first frame,
    // the nearest to where the arm is that holds for the whole pass.
    std::vector<IkSolution> starts;
    for (const auto& s : sols[b])
      if (s.within_limits) starts.push_back(s);
    if (starts.empty()) throw Error(where(b), Why(sols[b], arm));
    auto dist = [&](const IkSolution& s) {
      double d = 0;
      for (int i = 0; i < 6; ++i) d = std::max(d, std::abs(s.q[i] - prev[i]));
      return d;
    };
    std::stable_sort(starts.begin(), starts.end(), [&](const IkSolution& x, const IkSolution& y) {
      return dist(x) < dist(y);
    });
    std::vector<IkSolution> path;
    std::optional<Error> first_error;
    bool found = false;
    for (const auto& s : starts) {
      const auto err = follow(b, e, s.branch, prev, &path);
      if (!err) {
        found = true;
        break;
      }
      if (!first_error) first_error = err;
    }
    if (!found) throw *first_error;
    if (b == 0) out.branch = path.front().branch.Name();
    for (size_t i = b; i < e; ++i) {
      const IkSolution& s = path[i - b];
      const ScanFrame& f = plan.frames[i];
      out.min_wrist_margin_deg =
          std::min({out.min_wrist_margin_deg, std::abs(s.q[4]), 180 - std::abs(s.q[4])});
      for (int k = 0; k < 6; ++k)
        out.min_limit_margin_deg =
            std::min({out.min_limit_margin_deg, s.q[k] - arm.lower[k], arm.upper[k] - s.q[k]});
      out.samples.push_back(
          {f.time_s, f.pass, ToVPlus(X_BF[i] * X_FP), ToVPlus(X_BF[i]), s.q, f.table_deg});
    }
    prev = path.back().q;
    b = e;
  }
  return out;
}

namespace {

// A lower bound on the bodies' distance to the obstacles at a new pose, from the last measured
// pose. A box's points are convex combinations of its corners, moved rigidly, so each moves by at
// most the corners' largest move; a capsule is its segment grown by its radius, and the
// segment's points move by at most its ends' largest move, so the grown set does too. The
// distance to a fixed set changes by at most that move (it is 1-Lipschitz).
class DistanceBound {
 public:
  // True if the bodies are certainly further than `margin_mm` from every obstacle, with
  // kSpareMm to spare for FCL's own tolerance (about 1e-6 mm).
  bool Holds(const OrientedBox& box, const std::vector<Capsule>& caps, double margin_mm) {
    if (last_.empty() || !(distance_ > margin_mm)) return false;
    Points(box, caps, &now_);
    if (now_.size() != last_.size()) return false;
    double moved = 0;
    for (size_t k = 0; k < now_.size(); ++k) {
      const double d = (now_[k] - last_[k]).norm();
      if (!(d <= moved)) moved = d;  // a NaN stays, and fails the test below
    }
    return distance_ - moved > margin_mm + kSpareMm;
  }
  // Records the distance measured at this pose.
  void Measured(const OrientedBox& box, const std::vector<Capsule>& caps, double distance_mm) {
    Points(box, caps, &last_);
    distance_ = distance_mm;
  }

 private:
  static void Points(const OrientedBox& box,
                     const std::vector<Capsule>& caps,
                     std::vector<Eigen::Vector3d>* out) {
    out->clear();
    for (int c = 0; c < 8; ++c)
      out->push_back(box.X * Eigen::Vector3d((c & 1 ? 1 : -1) * box.half.x(),
                                             (c & 2 ? 1 : -1) * box.half.y(),
                                             (c & 4 ? 1 : -1) * box.half.z()));
    for (const Capsule& cap : caps) {
      out->push_back(cap.a);
      out->push_back(cap.b);
    }
  }

  static constexpr double kSpareMm = 1e-3;
  std::vector<Eigen::Vector3d> last_, now_;
  double distance_{0};
};

// A pose the clearance check visits: a frame, or a transit sample (frame -1) at time t.
struct TimelinePose {
  double t;
  int frame;
};

// Every frame of `plan`, and a sample every `step_s` along its transits, in time order.
std::vector<TimelinePose> ClearanceTimeline(const ScanPlan& plan, double step_s) {
  std::vector<TimelinePose> timeline;
  size_t next_frame = 0;
  for (const Move& m : plan.moves) {
    const bool captures = std::find(m.capture.begin(), m.capture.end(), 1) != m.capture.end();
    while (next_frame < plan.frames.size() && plan.frames[next_frame].time_s <= m.t1 + 1e-9 &&
           captures)
      timeline.push_back({plan.frames[next_frame].time_s, static_cast<int>(next_frame++)});
    if (captures) continue;
    // By index: on a long plan's clock a step may be too small to change t (the count is
    // predicted and bounded by robot/scan_size.h).
    const double n = std::ceil((m.t1 - m.t0) / step_s + 0.5);
    for (double i = 0; i < n; ++i) timeline.push_back({std::min(m.t0 + i * step_s, m.t1), -1});
  }
  std::stable_sort(
      timeline.begin(), timeline.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  return timeline;
}

// The arm's joints at pose p: the arm plan's at a frame; on a transit, the IK solution nearest to
// `*q` (the joints so far, kReady before any), which it updates. Throws Error out of reach.
Joints JointsAt(const RobotPlacement& robot,
                const ArmPlan& arm,
                const RigidTransform& X_FP,
                const RigidTransform& X_WP,
                const TimelinePose& p,
                std::optional<Joints>* q) {
  if (p.frame >= 0) {
    *q = arm.samples[p.frame].q;
    return **q;
  }
  const RigidTransform X_BF = robot.X_WB.inverse() * X_WP * X_FP.inverse();
  IkSolution s;
  // Between frames the arm may change branch (any solution nearest to where it is); the frames'
  // joints are the arm plan's.
  if (!NearestSolution(InverseKinematics(robot.arm, X_BF, robot.singularity_margin_deg),
                       q->value_or(kReady),
                       nullptr,
                       &s))
    throw Error(Str("transit at t = ",
                    p.t,
                    " s (flange at ",
                    FormatVPlus(ToVPlus(X_BF), 1),
                    " in the robot base)"),
                "out of reach or outside the joint limits");
  *q = s.q;
  return s.q;
}

// The refusal of pose p, `c` closer than `margin_mm`.
Error TooClose(const ScanPlan& plan, const TimelinePose& p, const Clearance& c, double margin_mm) {
  return Error(
      p.frame >= 0
          ? Str("frame ", p.frame, " (pass ", plan.frames[p.frame].pass, ", t = ", p.t, " s)")
          : Str("transit at t = ", p.t, " s"),
      Str(c.inside             ? Str("collision: the ", c.body, " is inside ")
          : c.distance_mm <= 0 ? Str("collision: the ", c.body, " overlaps ")
                               : Str("too close: the ", c.body, " is ", c.distance_mm, " mm from "),
          c.obstacle,
          " (clearance margin ",
          margin_mm,
          " mm)"));
}

}  // namespace

ClearanceReport CheckClearance(const ScanPlan& plan,
                               const OrientedBox& housing_P,
                               const CollisionWorld& world,
                               double margin_mm,
                               const RobotPlacement* robot,
                               const RigidTransform& X_FP,
                               const ArmPlan* arm,
                               double step_s,
                               ClearanceQuery query) {
  POVSCAN_THROW_UNLESS(!robot || (arm && arm->samples.size() == plan.frames.size()),
                       "CheckClearance",
                       "the arm plan does not match the scan's frames");
  ClearanceReport rep;
  rep.margin_mm = margin_mm;
  std::optional<Joints> q;
  DistanceBound skip;
  for (const TimelinePose& p : ClearanceTimeline(plan, step_s)) {
    if (p.frame < 0 && !plan.frames.empty() && p.t > plan.frames.back().time_s) break;
    const RigidTransform X_WP = p.frame >= 0 ? plan.frames[p.frame].X_WP : PoseAt(plan, p.t);
    const double table = p.frame >= 0 ? plan.frames[p.frame].table_deg : TableAt(plan, p.t);
    const RigidTransform X_TW =
        plan.table ? plan.table->X_WT(table).inverse() : RigidTransform::Identity();
    OrientedBox box = housing_P;
    box.X = X_TW * X_WP * housing_P.X;
    std::vector<Capsule> caps;
    if (robot) {
      const RigidTransform X_TB = X_TW * robot->X_WB;
      caps = ArmCapsules(robot->arm, JointsAt(*robot, *arm, X_FP, X_WP, p, &q));
      for (Capsule& c : caps) {
        c.a = X_TB * c.a;
        c.b = X_TB * c.b;
      }
    }
    ++rep.poses_checked;
    if (query == ClearanceQuery::kWhereMarginCouldFail && skip.Holds(box, caps, margin_mm))
      continue;
    const Clearance c = world.Query(caps, box);
    ++rep.poses_measured;
    skip.Measured(box, caps, c.distance_mm);
    if (c.distance_mm < rep.closest.distance_mm) {
      rep.closest = c;
      rep.time_s = p.t;
      rep.frame = p.frame;
    }
    if (c.distance_mm < margin_mm) throw TooClose(plan, p, c, margin_mm);
  }
  return rep;
}

void WriteJointCsv(const ArmPlan& arm, const std::filesystem::path& file) {
  std::ofstream out(file);
  POVSCAN_THROW_UNLESS(out.good(), file.string(), "cannot write file");
  out << "time_s,pass,tool_x_mm,tool_y_mm,tool_z_mm,tool_yaw_deg,tool_pitch_deg,tool_roll_deg,"
         "flange_x_mm,flange_y_mm,flange_z_mm,flange_yaw_deg,flange_pitch_deg,flange_roll_deg,"
         "j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg,table_deg\n"
      << std::setprecision(12);
  for (const auto& s : arm.samples) {
    out << s.time_s << ',' << s.pass;
    for (const VPlusLocation& l : {s.tool, s.flange})
      for (double v : {l.x, l.y, l.z, l.yaw, l.pitch, l.roll}) out << ',' << v + 0.0;  // no "-0"
    for (double q : s.q) out << ',' << q;
    out << ',' << s.table_deg << '\n';
  }
}

void WriteVPlusListing(const ArmPlan& arm,
                       const ScanPlan& plan,
                       double speed_mm_s,
                       const std::filesystem::path& file) {
  std::ofstream out(file);
  POVSCAN_THROW_UNLESS(out.good(), file.string(), "cannot write file");
  auto trans = [](const VPlusLocation& l) {
    std::ostringstream os;
    os << std::fixed << std::setprecision(3) << "TRANS(" << l.x + 0.0 << ", " << l.y + 0.0 << ", "
       << l.z + 0.0 << ", " << l.yaw + 0.0 << ", " << l.pitch + 0.0 << ", " << l.roll + 0.0 << ")";
    return os.str();
  };
  out << std::fixed << std::setprecision(3) << ".PROGRAM scan()\n"
      << "; Generated by povscan: " << plan.passes << " passes, " << arm.samples.size()
      << " laser frames; tool (probe) locations in the robot base frame (mm, deg, Z-Y-Z).\n"
      << "    TOOL " << trans(arm.tool_transform) << "\n"
      << "    SPEED " << speed_mm_s << " MMPS ALWAYS\n";
  for (size_t i = 0; i < arm.samples.size(); ++i) {
    const bool first = i == 0 || arm.samples[i - 1].pass != arm.samples[i].pass;
    const bool last = i + 1 == arm.samples.size() || arm.samples[i + 1].pass != arm.samples[i].pass;
    if (!first && !last) continue;
    out << "    MOVES " << trans(arm.samples[i].tool) << "   ; pass " << arm.samples[i].pass
        << (first ? " start" : " end");
    if (arm.samples[i].table_deg != 0) out << ", table at " << arm.samples[i].table_deg << " deg";
    out << "\n";
  }
  out << ".END\n";
}

}  // namespace povscan::robot
