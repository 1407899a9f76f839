#include "robot/scan_size.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace povscan::robot {

namespace {

// The clearance check's poses on a non-capturing move of duration d (one every step, both ends).
double ClearanceSamples(double d) { return std::ceil(d / kClearanceStepS + 0.5); }

// The trigger loop's frames on a capturing move of duration d: k / rate <= d (+ 1e-9 s).
double FramesOver(double d, double rate) { return std::floor((d + 1e-9) * rate) + 1; }

double RotationRadius(double speed, const MotionLimits& l) {
  return speed / (l.rotation_speed_deg_s * M_PI / 180);
}

double TableTurn(double deg0, double deg1, const MotionLimits& l) {
  return Trapezoid{std::abs(deg1 - deg0), l.table_speed_deg_s, l.table_acceleration_deg_s2}
      .Duration();
}

// Integral of f over [a, b] by the composite trapezoid rule (f smooth, monotone over the spiral).
template <typename F>
double Integrate(F f, double a, double b) {
  constexpr int kSteps = 4096;
  if (!(b > a)) return 0;
  const double h = (b - a) / kSteps;
  double sum = 0.5 * (f(a) + f(b));
  for (int i = 1; i < kSteps; ++i) sum += f(a + i * h);
  return sum * h;
}

PlanSize RasterSize(const ScanParams& p, double w, const std::optional<RotaryTable>& table) {
  const MotionLimits l = LimitsOf(p, table);
  const int along = AxisIndex(p.pass_direction), across = 1 - along;
  const double spacing = (1 - p.pass_overlap) * w;
  const double extent = p.region_max[across] - p.region_min[across];
  const double n =
      extent <= w ? 1 : 1 + std::ceil((extent - w) / spacing - 1e-9);  // as RasterPasses
  const double angles = static_cast<double>(p.table_angles.size());
  const double length = p.region_max[along] - p.region_min[along];
  const double pass_s = Trapezoid{length, p.speed_mm_s, l.acceleration_mm_s2}.Duration();
  // Neighbouring passes: a lateral step of `spacing`, turning round by 180 degrees if asked.
  const double radius = RotationRadius(l.transit_speed_mm_s, l);
  const double step_span = p.turn_round ? std::max(spacing, M_PI * radius) : spacing;
  const double step_s = Trapezoid{step_span, l.transit_speed_mm_s, l.acceleration_mm_s2}.Duration();
  PlanSize s;
  s.passes = n * angles;
  s.frames = s.passes * FramesOver(pass_s, p.frame_rate_hz);
  s.path_samples = 2 * s.passes + angles * (n - 1) * (2 + ClearanceSamples(step_s));
  // Between table angles the raster runs back the way it came: a table turn, and the probe
  // turning round on the spot if it turns round at all.
  for (size_t k = 1; k < p.table_angles.size(); ++k) {
    s.path_samples += ClearanceSamples(TableTurn(p.table_angles[k - 1], p.table_angles[k], l));
    if (p.turn_round)
      s.path_samples +=
          2 + ClearanceSamples(
                  Trapezoid{M_PI * radius, l.transit_speed_mm_s, l.acceleration_mm_s2}.Duration());
  }
  return s;
}

PlanSize SpiralSize(const ScanParams& p, double w, const std::optional<RotaryTable>& table) {
  const MotionLimits l = LimitsOf(p, table);
  const double spacing = (1 - p.pass_overlap) * w;
  const double r_max = 0.5 * (p.region_max - p.region_min).norm();
  const double k = spacing / (2 * M_PI);
  const double step = p.speed_mm_s / p.frame_rate_hz;
  const double phi0 = 1e-3, phi_end = (r_max + 0.5 * w) / k;
  const double radius = RotationRadius(p.speed_mm_s, l);
  // Waypoints: the spiral advances phi by min(0.01, step / 4 / (k sqrt(1 + phi^2))).
  const double waypoints =
      1 + Integrate(
              [&](double phi) { return std::max(100.0, k * std::hypot(1.0, phi) / (0.25 * step)); },
              phi0,
              phi_end);
  // The path parameter: arc length, or the heading's turn (1 + 1 / (1 + phi^2) per unit of phi)
  // times the rotation radius where that is longer.
  const double path = Integrate(
      [&](double phi) {
        return std::max(k * std::hypot(1.0, phi), (1 + 1 / (1 + phi * phi)) * radius);
      },
      phi0,
      phi_end);
  const double move_s = Trapezoid{path, p.speed_mm_s, l.acceleration_mm_s2}.Duration();
  const double angles = static_cast<double>(p.table_angles.size());
  PlanSize s;
  s.passes = angles * (std::floor((phi_end - phi0) / (2 * M_PI)) + 1);
  s.frames = angles * FramesOver(move_s, p.frame_rate_hz);
  s.path_samples = angles * waypoints;
  // Between table angles: the table turns, and the probe flies back from the rim to the centre.
  const double back_s =
      Trapezoid{std::max(r_max + 0.5 * w, M_PI * RotationRadius(l.transit_speed_mm_s, l)),
                l.transit_speed_mm_s,
                l.acceleration_mm_s2}
          .Duration();
  for (size_t a = 1; a < p.table_angles.size(); ++a)
    s.path_samples += ClearanceSamples(TableTurn(p.table_angles[a - 1], p.table_angles[a], l)) + 2 +
                      ClearanceSamples(back_s);
  return s;
}

double SizeOf(const PlanSize& s, WorkKind kind) {
  return kind == WorkKind::kPasses   ? s.passes
         : kind == WorkKind::kFrames ? s.frames
                                     : s.path_samples;
}

const std::vector<WorkKind>& PlanKinds() {
  static const std::vector<WorkKind> kKinds = {
      WorkKind::kPasses, WorkKind::kFrames, WorkKind::kPathSamples};
  return kKinds;
}

// What PredictScanSize depends on, for DrivingKey.
struct ScanInputs {
  ScanParams scan;
  double line_width_mm{0};
  std::optional<RotaryTable> table;
  double default_line_width_mm{0};  // the default probe's at this standoff
};

const std::vector<SizeDriver<ScanInputs>>& ScanDrivers() {
  static const ScanParams d;
  static const RotaryTable t;
  // Rates and steps first, extents last (DrivingKey takes the first reset that fits).
  static const std::vector<SizeDriver<ScanInputs>> kDrivers = {
      {"scan.speed", [](ScanInputs* in) { in->scan.speed_mm_s = d.speed_mm_s; }},
      {"scan.frame_rate", [](ScanInputs* in) { in->scan.frame_rate_hz = d.frame_rate_hz; }},
      {"scan.pass_overlap", [](ScanInputs* in) { in->scan.pass_overlap = d.pass_overlap; }},
      {"scan.acceleration",
       [](ScanInputs* in) { in->scan.acceleration_mm_s2 = d.acceleration_mm_s2; }},
      {"scan.transit_speed",
       [](ScanInputs* in) { in->scan.transit_speed_mm_s = d.transit_speed_mm_s; }},
      {"table.speed",
       [](ScanInputs* in) {
         if (in->table) in->table->speed_deg_s = t.speed_deg_s;
       }},
      {"table.acceleration",
       [](ScanInputs* in) {
         if (in->table) in->table->acceleration_deg_s2 = t.acceleration_deg_s2;
       }},
      {"probe", [](ScanInputs* in) { in->line_width_mm = in->default_line_width_mm; }},
      {"scan.table_angles", [](ScanInputs* in) { in->scan.table_angles = d.table_angles; }},
      {"scan.region",
       [](ScanInputs* in) {
         in->scan.region_min = d.region_min;
         in->scan.region_max = d.region_max;
       }},
  };
  return kDrivers;
}

// What PredictPassesSize depends on, for DrivingKey.
struct PassesInputs {
  std::vector<PassSpec> passes;
  MotionLimits limits;
  std::optional<RotaryTable> table;
};

const std::vector<SizeDriver<PassesInputs>>& PassesDrivers() {
  static const ScanParams d;
  static const MotionLimits m;
  static const std::vector<SizeDriver<PassesInputs>> kDrivers = {
      {"scan.speed",
       [](PassesInputs* in) {
         for (auto& p : in->passes) p.speed_mm_s = d.speed_mm_s;
       }},
      {"scan.frame_rate",
       [](PassesInputs* in) {
         for (auto& p : in->passes) p.frame_rate_hz = d.frame_rate_hz;
       }},
      {"scan.acceleration",
       [](PassesInputs* in) { in->limits.acceleration_mm_s2 = m.acceleration_mm_s2; }},
      {"scan.transit_speed",
       [](PassesInputs* in) { in->limits.transit_speed_mm_s = d.speed_mm_s; }},
      {"table.speed", [](PassesInputs* in) { in->limits.table_speed_deg_s = m.table_speed_deg_s; }},
      {"table.acceleration",
       [](PassesInputs* in) {
         in->limits.table_acceleration_deg_s2 = m.table_acceleration_deg_s2;
       }},
  };
  return kDrivers;
}

}  // namespace

PlanSize PredictPassesSize(const std::vector<PassSpec>& passes,
                           const MotionLimits& limits,
                           const std::optional<RotaryTable>&) {
  PlanSize s;
  s.passes = static_cast<double>(passes.size());
  if (passes.empty()) return s;
  RigidTransform current = PassPose(passes.front(), false);
  double table_deg = passes.front().table_deg;
  for (const PassSpec& p : passes) {
    if (std::abs(p.table_deg - table_deg) >= 1e-12)
      s.path_samples += ClearanceSamples(TableTurn(table_deg, p.table_deg, limits));
    table_deg = p.table_deg;
    const RigidTransform start = PassPose(p, false);
    // As the plan builder: a transit unless the probe is already there (span under 1e-9).
    const double d_mm = (start.translation() - current.translation()).norm();
    const double turn = Eigen::AngleAxisd(current.linear().transpose() * start.linear()).angle();
    if (std::max(d_mm, turn) >= 1e-9)
      s.path_samples += 2 + ClearanceSamples(TransitDuration(current, start, limits));
    const double d =
        Trapezoid{(p.b - p.a).norm(), p.speed_mm_s, limits.acceleration_mm_s2}.Duration();
    s.frames += FramesOver(d, p.frame_rate_hz);
    s.path_samples += 2;
    current = PassPose(p, true);
  }
  return s;
}

PlanSize PredictScanSize(const ScanParams& params,
                         double line_width_mm,
                         const std::optional<RotaryTable>& table) {
  return params.pattern == ScanPattern::kSpiral ? SpiralSize(params, line_width_mm, table)
                                                : RasterSize(params, line_width_mm, table);
}

std::string ScanSizeKey(const ScanParams& params,
                        double line_width_mm,
                        const std::optional<RotaryTable>& table,
                        WorkKind kind) {
  const Probe probe = DesignProbe(ProbeDesign{}, LaserModel{}, SensorTiming{});
  const double standoff = std::clamp(params.standoff_mm, probe.near_mm, probe.far_mm);
  const ScanInputs in{params, line_width_mm, table, LineWidthAt(probe, standoff)};
  return DrivingKey(
      in,
      ScanDrivers(),
      [&](const ScanInputs& x) {
        return SizeOf(PredictScanSize(x.scan, x.line_width_mm, x.table), kind);
      },
      params.budget.limits.Of(kind),
      "scan.region");  // passes, frames and path samples all grow with it
}

void CheckScanSize(const ScanParams& params,
                   double line_width_mm,
                   const std::optional<RotaryTable>& table) {
  const PlanSize size = PredictScanSize(params, line_width_mm, table);
  for (WorkKind kind : PlanKinds())
    if (!WithinLimit(params.budget.limits, kind, SizeOf(size, kind)))
      CheckWork(
          params.budget, kind, SizeOf(size, kind), ScanSizeKey(params, line_width_mm, table, kind));
}

void CheckPassesSize(const std::vector<PassSpec>& passes,
                     const MotionLimits& limits,
                     const std::optional<RotaryTable>& table,
                     const WorkBudget& budget) {
  const PlanSize size = PredictPassesSize(passes, limits, table);
  for (WorkKind kind : PlanKinds()) {
    if (WithinLimit(budget.limits, kind, SizeOf(size, kind))) continue;
    const PassesInputs in{passes, limits, table};
    const std::string key = DrivingKey(
        in,
        PassesDrivers(),
        [&](const PassesInputs& x) {
          return SizeOf(PredictPassesSize(x.passes, x.limits, x.table), kind);
        },
        budget.limits.Of(kind));
    CheckWork(budget, kind, SizeOf(size, kind), key);
  }
}

}  // namespace povscan::robot
