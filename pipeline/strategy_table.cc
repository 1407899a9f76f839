#include "pipeline/strategy_table.h"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "core/error.h"
#include "core/yaml_reader.h"

namespace povscan::pipeline {

bool StrategyVerdict::CoverageHolds(double target) const {
  return adaptive_coverage >= target && adaptive_coverage >= best_raster_coverage;
}

bool StrategyVerdict::TimeHoldsAny(double ratio) const {
  return !cheapest_any || adaptive_time_s <= ratio * cheapest_any->time_s;
}

bool StrategyVerdict::TimeHoldsAlong(double ratio) const {
  return !cheapest_along || adaptive_time_s <= ratio * cheapest_along->time_s;
}

std::optional<bool> StrategyVerdict::RmsHolds() const {
  if (std::isnan(adaptive_rms) || !rms_reference || std::isnan(rms_reference->rms))
    return std::nullopt;
  return adaptive_rms <= rms_reference->rms;
}

std::optional<bool> StrategyVerdict::RmsHoldsEveryPoint() const {
  if (std::isnan(adaptive_rms_every_point) || !rms_reference || std::isnan(rms_reference->rms))
    return std::nullopt;
  return adaptive_rms_every_point <= rms_reference->rms;
}

StrategyVerdict JudgeStrategies(const std::vector<StrategyRow>& rows,
                                robot::PassAxis pass_direction) {
  POVSCAN_THROW_UNLESS(!rows.empty() && rows.back().name == "adaptive",
                       "compare-strategies",
                       "the last row must be the adaptive strategy's");
  const StrategyRow& ad = rows.back();
  StrategyVerdict v;
  v.adaptive_coverage = ad.coverage;
  v.adaptive_time_s = ad.time_s;
  v.adaptive_rms = ad.rms;
  v.adaptive_rms_every_point = ad.rms_every_point;
  const std::string along = Str("raster_", NameOf(robot::PassAxisNames(), pass_direction), "_");
  std::optional<StrategyRow>& best = v.best_raster;
  for (const auto& r : rows) {
    if (r.name.rfind("raster_", 0) != 0) continue;
    const bool is_along = r.name.rfind(along, 0) == 0;
    if (!best || r.coverage > best->coverage ||
        (r.coverage == best->coverage && r.time_s < best->time_s))
      best = r;
    v.best_raster_coverage = std::max(v.best_raster_coverage, r.coverage);
    if (is_along) v.best_along_coverage = std::max(v.best_along_coverage, r.coverage);
    if (r.coverage < ad.coverage) continue;
    if (!v.cheapest_any || r.time_s < v.cheapest_any->time_s) v.cheapest_any = r;
    if (is_along && (!v.cheapest_along || r.time_s < v.cheapest_along->time_s))
      v.cheapest_along = r;
  }
  v.rms_reference = v.cheapest_any ? v.cheapest_any : best;
  return v;
}

std::string FixedOrDash(double v, int precision) {
  if (std::isnan(v)) return "-";
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision) << v;
  return os.str();
}

namespace {

std::string VerdictLine(const std::string& which,
                        const std::optional<StrategyRow>& cheapest,
                        double best,
                        const StrategyVerdict& v) {
  std::ostringstream md;
  md << std::fixed << std::setprecision(2) << "Rasters " << which << ": ";
  if (cheapest)
    md << "the cheapest reaching the adaptive coverage (" << 100 * v.adaptive_coverage << " %) is "
       << cheapest->name << ", " << cheapest->time_s << " s; adaptive takes " << v.adaptive_time_s
       << " s = " << 100 * v.adaptive_time_s / cheapest->time_s << " % of it.\n";
  else
    md << "none reaches the adaptive coverage (" << 100 * v.adaptive_coverage
       << " %); the best covers " << 100 * best << " %.\n";
  return md.str();
}

}  // namespace

StrategyTables TabulateStrategies(const std::vector<StrategyRow>& rows,
                                  robot::PassAxis pass_direction) {
  const StrategyVerdict v = JudgeStrategies(rows, pass_direction);
  std::ostringstream csv, md;
  csv << "strategy,passes,frames,points,path_length_mm,scan_time_s,coverage,rms_mm,"
         "rms_every_point_mm\n"
      << std::setprecision(10);
  md << "| strategy | passes | frames | points | path (mm) | scan time (s) | coverage | RMS (mm) "
        "|\n"
     << "| --- | --- | --- | --- | --- | --- | --- | --- |\n";
  for (const auto& r : rows) {
    csv << r.name << ',' << r.passes << ',' << r.frames << ',' << r.points << ',' << r.path_mm
        << ',' << r.time_s << ',' << r.coverage << ',' << r.rms << ',' << r.rms_every_point << '\n';
    md << std::fixed << "| " << r.name << " | " << r.passes << " | " << r.frames << " | "
       << r.points << " | " << std::setprecision(0) << r.path_mm << " | " << std::setprecision(2)
       << r.time_s << " | " << std::setprecision(2) << 100 * r.coverage << " % | "
       << FixedOrDash(r.rms, 4) << " |\n";
  }
  const std::string axis = NameOf(robot::PassAxisNames(), pass_direction);
  md << "\n"
     << VerdictLine("along " + axis, v.cheapest_along, v.best_along_coverage, v) << "\n"
     << VerdictLine("in either direction", v.cheapest_any, v.best_raster_coverage, v);
  if (!std::isnan(v.adaptive_rms_every_point))
    md << "\nThe adaptive cloud keeps one point per redundancy cell (RMS above); over every merged "
          "point, as a raster keeps them, its RMS is "
       << FixedOrDash(v.adaptive_rms_every_point, 4) << " mm.\n";
  return {csv.str(), md.str()};
}

}  // namespace povscan::pipeline
