// The social force model of Helbing and Molnar (1995, Phys. Rev. E 51, 4282) that steers the
// walking humans.
//
// Acceleration of walker a (all in SI units, the forces are per unit mass):
//
//   F_a = (v0_a e_a - v_a) / tau                              goal attraction (relaxation)
//       + sum_b w(e_a, r_b - r_a) * (-grad V_ab(b_ab))         other people and the robot
//       + sum_B (-grad U_aB(|r_aB|))                           walls and object edges
//       + w * (-grad U(|r_a - r_robot| - robot radius))        the robot's body (ours, Agent)
//
//   V_ab(b) = V0 exp(-b / sigma),  2 b = sqrt((|r_ab| + |r_ab - s_b|)^2 - |s_b|^2),
//             r_ab = r_a - r_b,    s_b = v_b * step_time        (elliptic, along b's motion)
//   U_aB(d) = U0 exp(-d / R),      d = distance from r_a to the nearest point of B
//   w = 1 when b is within the field of view (angle to e_a <= fov_half_angle), else c
//
// e_a points to the walker's current waypoint (the next point of its A* path, so it turns
// corners instead of pushing into them). The speed is capped at max_speed_factor * v0_a.
// Integration is semi-implicit Euler (v += F dt, then r += v dt).
//
// Never through walls: after each step a walker closer than body_radius to a room wall is put
// back at body_radius along the wall's normal and loses the velocity component into the wall.
// Steps are much shorter than body_radius (1.56 m/s * 0.05 s = 0.08 m < 0.25 m), so a walker
// kept at body_radius cannot jump across a wall in one step.
#pragma once

#include <vector>

#include "sngnn2d/sim/geometry.hpp"

namespace sngnn2d::sim {

/// Parameters. Defaults are Helbing and Molnar's (1995) unless marked otherwise.
struct SocialForceParams {
  double tau_s = 0.5;        ///< relaxation time [s]
  double v0_m2ps2 = 2.1;     ///< V0, person-person potential strength [m^2/s^2]
  double sigma_m = 0.3;      ///< sigma, its range [m]
  double u0_m2ps2 = 10.0;    ///< U0, wall potential strength [m^2/s^2]
  double r_m = 0.2;          ///< R, its range [m]
  double step_time_s = 2.0;  ///< Delta t of the elliptic potential [s]
  double fov_half_angle_rad = 1.7453292519943295;  ///< phi = 100 degrees (2 phi = 200 degrees)
  double out_of_view_factor = 0.5;                 ///< c
  double max_speed_factor = 1.3;                   ///< v_max = 1.3 v0
  double body_radius_m = 0.25;                     ///< hard wall constraint [m] (ours)
  double interaction_range_m = 6.0;  ///< people farther than this are ignored [m] (ours, speed)

  /// @throws ConfigError naming the field and value.
  void validate() const;
};

/// A walker's state.
struct Walker {
  Point2 position = Point2::Zero();
  Point2 velocity = Point2::Zero();
  Point2 target = Point2::Zero();  ///< the point it heads for (current waypoint) [m]
  double desired_speed = 1.0;      ///< v0 [m/s]
};

/// Another agent a walker reacts to: a person (walking or standing) or the robot.
struct Agent {
  Point2 position = Point2::Zero();
  Point2 velocity = Point2::Zero();
  /// > 0 for the robot: besides the person potential V, the walker is repelled from the agent's
  /// body (a disc of this radius [m]) like from a wall, U0 exp(-d / R) with d the distance to the
  /// disc (ours: with V alone, whose ellipse assumes the one ahead walks away, a walker catching
  /// up with the slower robot walks into it).
  double body_radius_m = 0.0;
};

/// The total acceleration on `walker` [m/s^2] from its target, `others` and `obstacles` (room
/// walls and object edges).
Point2 socialForce(const Walker& walker, const std::vector<Agent>& others,
                   const std::vector<Segment>& obstacles, const SocialForceParams& params);

/// Advances one walker by dt [s] under `force`: semi-implicit Euler, speed cap, then the hard
/// constraint against `walls` (room walls only) and `room` (a step that would leave the room
/// polygon is cancelled).
void integrateWalker(Walker& walker, const Point2& force, const std::vector<Segment>& walls,
                     const std::vector<Point2>& room, const SocialForceParams& params, double dt);

}  // namespace sngnn2d::sim
