// The paper's per-episode navigation metrics, from a sampled trajectory.
//
// Samples k = 0 .. N-1 (one per simulation step, t increasing), robot pose (p_k, yaw_k), the
// humans' positions h_k,j and the interaction segments S_k,m at that step:
//
//   tau    = t_{N-1} - t_0                                     navigation time [s]
//   d_t    = sum_k |p_k - p_{k-1}|                             travelled distance [m]
//   CHC    = sum_k |wrap(yaw_k - yaw_{k-1})|                   cumulative heading changes [rad]
//   d_k    = min_j |p_k - h_k,j| - body_offset                 distance to the nearest human [m]
//   d_min  = min_k d_k (+infinity with no humans)
//   si_i   = 100 * #{k : d_k < intimate_m} / N                 intimate-space intrusions [%]
//   si_p   = 100 * #{k : d_k < personal_m} / N                 personal-space intrusions [%]
//   si_r   = 100 * #{k : min_m dist(p_k, S_k,m) - body_offset < interaction_m} / N   [%]
//
// body_offset is the robot's radius in the simulator (distances are measured from the robot's
// body, not its centre, to the human's centre or the interaction segment); 0 measures from the
// centre. The thresholds are the paper's: 0.45 m, 1.2 m and 0.5 m.
//
// Split by group (a human is "walking" when its sample's walking flag is set, SimHuman::walking;
// humans without a flag count as standing): d_k^W and d_k^S are d_k over the walking and the
// standing humans only, and
//
//   si_i_walking = 100 * #{k : d_k^W < intimate_m} / N,   si_p_walking = 100 * #{k : d_k^W <
//   personal_m} / N,   si_p_standing = 100 * #{k : d_k^S < personal_m} / N            [%]
//
// (NaN when no sample has a human of that group).
//
// Time to collision (constant velocity): with the robot at p_k moving at u_k and human j at h_kj
// moving at v_kj, r = h_kj - p_k, w = v_kj - u_k and R = robot_radius_m + human_radius_m,
//
//   TTC_kj = 0                                          when |r| <= R (already in contact)
//          = the smallest t >= 0 with |r + w t| = R     when there is one
//          = +infinity                                  otherwise (never on a collision course)
//   TTC_k  = min_j TTC_kj (+infinity with no humans)
//   ttc_min = min_k TTC_k [s];   ttc_lt1, ttc_lt2 = 100 * #{k : TTC_k < 1 s, < 2 s} / N   [%]
#pragma once

#include <vector>

#include "sngnn2d/sim/geometry.hpp"

namespace sngnn2d::sim {

struct TrajectorySample {
  double t = 0.0;  ///< [s]
  Point2 robot = Point2::Zero();
  double yaw = 0.0;
  std::vector<Point2> humans;
  std::vector<Segment> interactions;
  Point2 robot_velocity = Point2::Zero();     ///< [m/s], for the TTC
  std::vector<Point2> human_velocities = {};  ///< [m/s], one per human; empty: all at rest
  std::vector<bool> human_walking = {};       ///< one per human; empty: all standing
};

struct MetricsOptions {
  double intimate_m = 0.45;
  double personal_m = 1.2;
  double interaction_m = 0.5;
  double body_offset_m = 0.0;   ///< subtracted from every distance (the robot's radius)
  double robot_radius_m = 0.3;  ///< R of the TTC is the sum of the two radii [m]
  double human_radius_m = 0.25;

  /// @throws ConfigError naming the field and value.
  void validate() const;
};

struct EpisodeMetrics {
  double tau = 0.0;            ///< [s]
  double d_t = 0.0;            ///< [m]
  double chc = 0.0;            ///< [rad]
  double d_min = 0.0;          ///< [m]; +infinity when no human was ever present
  double si_i = 0.0;           ///< [%]
  double si_p = 0.0;           ///< [%]
  double si_r = 0.0;           ///< [%]
  double si_i_walking = 0.0;   ///< [%]; NaN when no walking human was ever present
  double si_p_walking = 0.0;   ///< [%]; NaN when no walking human was ever present
  double si_p_standing = 0.0;  ///< [%]; NaN when no standing human was ever present
  double ttc_min = 0.0;        ///< [s]; +infinity when never on a collision course
  double ttc_lt1 = 0.0;        ///< [%] of steps with TTC_k < 1 s
  double ttc_lt2 = 0.0;        ///< [%] of steps with TTC_k < 2 s
};

/// TTC between a disc at `p` moving at `u` and one at `h` moving at `v` that touch at centre
/// distance `radius` (the definition above) [s]: 0 in contact, +infinity when never on a collision
/// course.
double timeToCollision(const Point2& p, const Point2& u, const Point2& h, const Point2& v,
                       double radius);

/// The metrics above. An empty trajectory gives all zeros, d_min = ttc_min = +infinity and the
/// group metrics NaN.
/// @throws ConfigError for invalid options.
EpisodeMetrics computeMetrics(const std::vector<TrajectorySample>& samples,
                              const MetricsOptions& options = {});

}  // namespace sngnn2d::sim
