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
  check::nonNegative(robot_radius_m, kWhere, "robot_radius_m");
  check::nonNegative(human_radius_m, kWhere, "human_radius_m");
}

double timeToCollision(const Point2& p, const Point2& u, const Point2& h, const Point2& v,
                       double radius) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Point2 r = h - p;
  const Point2 w = v - u;
  const double c = r.squaredNorm() - radius * radius;
  if (c <= 0.0) return 0.0;  // in contact
  // |r + w t|^2 = R^2  <=>  a t^2 + b t + c = 0 with a = |w|^2, b = 2 r.w; with c > 0 both roots
  // have the sign of -b, so a collision ahead needs b < 0 (closing in) and a real root.
  const double a = w.squaredNorm();
  const double b = 2.0 * r.dot(w);
  if (a <= 0.0 || b >= 0.0) return kInf;
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return kInf;  // passes by
  // The smaller root, written so that it does not cancel: 2c / (-b + sqrt(disc)).
  return 2.0 * c / (-b + std::sqrt(disc));
}

EpisodeMetrics computeMetrics(const std::vector<TrajectorySample>& samples,
                              const MetricsOptions& options) {
  options.validate();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  constexpr double kTtc1S = 1.0;  // the thresholds of ttc_lt1 and ttc_lt2 [s]
  constexpr double kTtc2S = 2.0;
  EpisodeMetrics m;
  m.d_min = kInf;
  m.ttc_min = kInf;
  m.si_i_walking = m.si_p_walking = m.si_p_standing = kNaN;
  if (samples.empty()) return m;
  m.tau = samples.back().t - samples.front().t;
  const double radius = options.robot_radius_m + options.human_radius_m;
  std::size_t intimate = 0, personal = 0, interaction = 0;
  std::size_t intimate_w = 0, personal_w = 0, personal_s = 0, ttc1 = 0, ttc2 = 0;
  bool any_walking = false, any_standing = false;
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const TrajectorySample& s = samples[k];
    if (k > 0) {
      m.d_t += (s.robot - samples[k - 1].robot).norm();
      m.chc += std::abs(wrapAngle(s.yaw - samples[k - 1].yaw));
    }
    double d = kInf, d_walking = kInf, d_standing = kInf, ttc = kInf;
    for (std::size_t j = 0; j < s.humans.size(); ++j) {
      const Point2& h = s.humans[j];
      const double dj = (s.robot - h).norm() - options.body_offset_m;
      d = std::min(d, dj);
      const bool walking = j < s.human_walking.size() && s.human_walking[j];
      if (walking) {
        any_walking = true;
        d_walking = std::min(d_walking, dj);
      } else {
        any_standing = true;
        d_standing = std::min(d_standing, dj);
      }
      const Point2 v = j < s.human_velocities.size() ? s.human_velocities[j] : Point2::Zero();
      ttc = std::min(ttc, timeToCollision(s.robot, s.robot_velocity, h, v, radius));
    }
    m.d_min = std::min(m.d_min, d);
    if (d < options.intimate_m) ++intimate;
    if (d < options.personal_m) ++personal;
    if (d_walking < options.intimate_m) ++intimate_w;
    if (d_walking < options.personal_m) ++personal_w;
    if (d_standing < options.personal_m) ++personal_s;
    m.ttc_min = std::min(m.ttc_min, ttc);
    if (ttc < kTtc1S) ++ttc1;
    if (ttc < kTtc2S) ++ttc2;
    const double di = distanceToSegments(s.robot, s.interactions) - options.body_offset_m;
    if (di < options.interaction_m) ++interaction;
  }
  const double n = static_cast<double>(samples.size());
  auto percent = [n](std::size_t count) { return 100.0 * static_cast<double>(count) / n; };
  m.si_i = percent(intimate);
  m.si_p = percent(personal);
  m.si_r = percent(interaction);
  if (any_walking) {
    m.si_i_walking = percent(intimate_w);
    m.si_p_walking = percent(personal_w);
  }
  if (any_standing) m.si_p_standing = percent(personal_s);
  m.ttc_lt1 = percent(ttc1);
  m.ttc_lt2 = percent(ttc2);
  return m;
}

}  // namespace sngnn2d::sim
