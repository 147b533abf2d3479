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
};

struct MetricsOptions {
  double intimate_m = 0.45;
  double personal_m = 1.2;
  double interaction_m = 0.5;
  double body_offset_m = 0.0;  ///< subtracted from every distance (the robot's radius)

  /// @throws ConfigError naming the field and value.
  void validate() const;
};

struct EpisodeMetrics {
  double tau = 0.0;    ///< [s]
  double d_t = 0.0;    ///< [m]
  double chc = 0.0;    ///< [rad]
  double d_min = 0.0;  ///< [m]; +infinity when no human was ever present
  double si_i = 0.0;   ///< [%]
  double si_p = 0.0;   ///< [%]
  double si_r = 0.0;   ///< [%]
};

/// The metrics above. An empty trajectory gives all zeros and d_min = +infinity.
/// @throws ConfigError for invalid options.
EpisodeMetrics computeMetrics(const std::vector<TrajectorySample>& samples,
                              const MetricsOptions& options = {});

}  // namespace sngnn2d::sim
