#include "sngnn2d/sim/controller.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/base/geometry.hpp"

namespace sngnn2d::sim {

void RobotLimits::validate() const {
  constexpr const char* kWhere = "RobotLimits::validate";
  check::positive(radius_m, kWhere, "radius_m");
  check::positive(max_speed_mps, kWhere, "max_speed_mps");
  check::positive(max_accel_mps2, kWhere, "max_accel_mps2");
  check::positive(max_decel_mps2, kWhere, "max_decel_mps2");
  check::positive(max_angular_speed_rps, kWhere, "max_angular_speed_rps");
  check::positive(max_angular_accel_rps2, kWhere, "max_angular_accel_rps2");
}

void TrackerOptions::validate() const {
  constexpr const char* kWhere = "TrackerOptions::validate";
  check::positive(lookahead_m, kWhere, "lookahead_m");
  check::positive(heading_gain, kWhere, "heading_gain");
  check::positive(rotate_in_place_rad, kWhere, "rotate_in_place_rad");
}

VelocityCommand trackPath(const RobotState& robot, const std::vector<Point2>& path,
                          const RobotLimits& limits, const TrackerOptions& options) {
  if (path.empty()) return {};
  // Nearest path vertex (paths are replanned from the robot, so it is near the front).
  std::size_t nearest = 0;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < path.size(); ++k) {
    const double d = (path[k] - robot.position).squaredNorm();
    if (d < best) {
      best = d;
      nearest = k;
    }
  }
  std::size_t target = nearest;
  double arc = 0.0;
  while (target + 1 < path.size() && arc < options.lookahead_m) {
    arc += (path[target + 1] - path[target]).norm();
    ++target;
  }
  const Point2 goal = path.back();
  const Point2 to = path[target] - robot.position;
  if (to.norm() < 1e-9) return {};
  const double alpha = wrapAngle(std::atan2(to.y(), to.x()) - robot.yaw);
  VelocityCommand cmd;
  cmd.w = std::clamp(options.heading_gain * alpha, -limits.max_angular_speed_rps,
                     limits.max_angular_speed_rps);
  if (std::abs(alpha) <= options.rotate_in_place_rad) {
    const double c = std::cos(alpha);
    const double d_goal = (goal - robot.position).norm();
    cmd.v = std::min(limits.max_speed_mps * c * c, std::sqrt(2.0 * limits.max_decel_mps2 * d_goal));
  }
  return cmd;
}

RobotState stepRobot(const RobotState& robot, const VelocityCommand& command,
                     const RobotLimits& limits, double dt) {
  RobotState next = robot;
  const double v_cmd = std::clamp(command.v, 0.0, limits.max_speed_mps);
  const double w_cmd =
      std::clamp(command.w, -limits.max_angular_speed_rps, limits.max_angular_speed_rps);
  next.v = robot.v +
           std::clamp(v_cmd - robot.v, -limits.max_decel_mps2 * dt, limits.max_accel_mps2 * dt);
  next.w = robot.w + std::clamp(w_cmd - robot.w, -limits.max_angular_accel_rps2 * dt,
                                limits.max_angular_accel_rps2 * dt);
  next.yaw = wrapAngle(robot.yaw + next.w * dt);
  next.position = robot.position + next.v * dt * headingVector(next.yaw);
  return next;
}

}  // namespace sngnn2d::sim
