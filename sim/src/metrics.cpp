#include "sngnn2d/sim/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/base/geometry.hpp"

namespace sngnn2d::sim {

void MetricsOptions::validate() const {
  constexpr const char* kWhere = "MetricsOptions::validate";
  check::nonNegative(intimate_m, kWhere, "intimate_m");
  check::nonNegative(personal_m, kWhere, "personal_m");
  check::nonNegative(interaction_m, kWhere, "interaction_m");
  check::nonNegative(body_offset_m, kWhere, "body_offset_m");
}

EpisodeMetrics computeMetrics(const std::vector<TrajectorySample>& samples,
                              const MetricsOptions& options) {
  options.validate();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  EpisodeMetrics m;
  m.d_min = kInf;
  if (samples.empty()) return m;
  m.tau = samples.back().t - samples.front().t;
  std::size_t intimate = 0, personal = 0, interaction = 0;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const TrajectorySample& s = samples[k];
    if (k > 0) {
      m.d_t += (s.robot - samples[k - 1].robot).norm();
      m.chc += std::abs(wrapAngle(s.yaw - samples[k - 1].yaw));
    }
    double d = kInf;
    for (const Point2& h : s.humans) d = std::min(d, (s.robot - h).norm() - options.body_offset_m);
    m.d_min = std::min(m.d_min, d);
    if (d < options.intimate_m) ++intimate;
    if (d < options.personal_m) ++personal;
    const double di = distanceToSegments(s.robot, s.interactions) - options.body_offset_m;
    if (di < options.interaction_m) ++interaction;
  }
  const double n = static_cast<double>(samples.size());
  m.si_i = 100.0 * static_cast<double>(intimate) / n;
  m.si_p = 100.0 * static_cast<double>(personal) / n;
  m.si_r = 100.0 * static_cast<double>(interaction) / n;
  return m;
}

}  // namespace sngnn2d::sim
