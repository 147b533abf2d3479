// The robot: a differential-drive disc, its limits, and the path-tracking controller.
//
// Kinematics (unicycle), per time step dt:
//   v  <- v + clamp(v_cmd - v, -decel dt, +accel dt),   v in [0, max_speed]  (no reversing)
//   w  <- w + clamp(w_cmd - w, -ang_accel dt, +ang_accel dt),   |w| <= max_angular_speed
//   yaw <- yaw + w dt;   (x, y) <- (x, y) + v dt (cos yaw, sin yaw)
//
// Controller ("turn towards a look-ahead point, then go"): the look-ahead point is the first path
// point at least lookahead_m of arc length past the path point nearest the robot (the path's end
// if it is shorter). With alpha the bearing of that point in the robot frame,
//   w_cmd = clamp(heading_gain * alpha, +-max_angular_speed)
//   v_cmd = 0 when |alpha| > rotate_in_place_rad, else
//           max_speed * cos(alpha)^2, limited to sqrt(2 decel d_goal) to stop at the goal.
#pragma once

#include <vector>

#include "sngnn2d/sim/geometry.hpp"

namespace sngnn2d::sim {

/// Limits of the simulated robot (ours; a small indoor base such as the paper's).
struct RobotLimits {
  double radius_m = 0.3;                ///< body disc [m]
  double max_speed_mps = 0.5;           ///< forward [m/s]; no reversing
  double max_accel_mps2 = 0.5;          ///< [m/s^2]
  double max_decel_mps2 = 1.0;          ///< [m/s^2]
  double max_angular_speed_rps = 1.2;   ///< [rad/s]
  double max_angular_accel_rps2 = 3.0;  ///< [rad/s^2]

  /// @throws ConfigError naming the field and value.
  void validate() const;
};

struct RobotState {
  Point2 position = Point2::Zero();
  double yaw = 0.0;
  double v = 0.0;  ///< forward speed [m/s]
  double w = 0.0;  ///< angular speed [rad/s]
};

struct VelocityCommand {
  double v = 0.0;
  double w = 0.0;
};

struct TrackerOptions {
  double lookahead_m = 0.5;
  double heading_gain = 2.0;         ///< [1/s]
  double rotate_in_place_rad = 0.9;  ///< turn on the spot above this bearing

  /// @throws ConfigError naming the field and value.
  void validate() const;
};

/// The command that follows `path` (world points, first near the robot) towards its last point.
/// An empty path gives a stop command.
VelocityCommand trackPath(const RobotState& robot, const std::vector<Point2>& path,
                          const RobotLimits& limits, const TrackerOptions& options);

/// The state after dt under `command` with the limits above (no collision handling).
RobotState stepRobot(const RobotState& robot, const VelocityCommand& command,
                     const RobotLimits& limits, double dt);

}  // namespace sngnn2d::sim
