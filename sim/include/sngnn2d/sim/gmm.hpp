// The Gaussian proxemics baseline ("GMM", after Vega et al. 2019 as used in the SNGNN-2D paper):
// a social cost map on the engine's 73 x 73 grid, in the engine's cell order and robot frame
// (docs/conventions.md), built from the same Scene the network sees.
//
// Personal space of a human at h with heading e (an asymmetric Gaussian, Kirby 2010): for a point
// p, with a = (p - h) . e along the heading and l = (p - h) . e_perp across it,
//
//     g_h(p) = exp(-(a^2 / (2 s_a^2) + l^2 / (2 sigma_side^2))),
//     s_a = sigma_front when a >= 0, sigma_rear when a < 0
//
// Interaction space between two interacting entities at q1 and q2 (human-human or human-object):
// a Gaussian centred at the midpoint m, oriented along u = (q2 - q1) / |q2 - q1|,
//
//     g_i(p) = exp(-(((p - m) . u)^2 / (2 s_along^2) + ((p - m) . u_perp)^2 / (2 sigma_across^2))),
//     s_along = max(along_factor * |q2 - q1|, along_min)
//
// cost(p) = max over every g_h and g_i (and 0 with nobody around), in [0, 1]. Walls play no part:
// the planner grid adds them as lethal obstacles.
//
// The velocity-stretched variant ("gmm-vel", gmmVelCostMap): the personal space of a human moving
// at speed s = |v| >= still_speed is turned to the direction of its velocity v, and its variance
// in front (a >= 0 along v) is multiplied by 1 + speed_factor * s:
//
//     s_a = sigma_front * sqrt(1 + speed_factor * s) when a >= 0, sigma_rear when a < 0
//
// with sigma_side unchanged; below still_speed the human's Gaussian is gmm's. This is the
// proxemic layer of ROS's social_navigation_layers (D. V. Lu, wg-perception/people,
// proxemic_layer.cpp: front variance covariance * (1 + factor * |v|), factor 5 by default, the
// front half-plane along the velocity) and of robotics-upo's nav2_social_costmap_plugin
// (social_layer.cpp: the same stretch with speed_factor_multiplier = 5, used from 0.1 m/s, its
// tolerance_vel_still), on our Gaussians. Both scale the whole layer by an amplitude on Nav2's
// 0..254 scale (77 and 255 by default); ours is a cost in [0, 1] with amplitude 1, gmm's, so that
// with every speed zero gmm-vel is gmm. A social cost is only a weight in our planner, never
// lethal (navigation.hpp). Interaction spaces are gmm's.
#pragma once

#include "sngnn2d/scene.hpp"
#include "sngnn2d/types.hpp"

namespace sngnn2d::sim {

/// Spreads of the Gaussians [m]. The personal space has the shape of Kirby's (2010, Fig. A.1:
/// sigma_h : sigma_s : sigma_r = 2 : 4/3 : 1, the values the RoboComp social navigation of Vega
/// et al. starts from) scaled by 1/2, so that the cost is 0.5 at 1.18 m ahead (Hall's personal
/// distance, 1.2 m), 0.78 m to the side and 0.59 m behind. Kirby's values read as metres make a
/// few people's Gaussians cover a whole room with cost near 1, so that their maximum no longer
/// says where the people are (docs/navigation.md shows what that did). The interaction spreads
/// are ours.
struct GmmParams {
  double sigma_front_m = 1.0;
  double sigma_rear_m = 0.5;
  double sigma_side_m = 2.0 / 3.0;
  double interaction_along_factor = 0.5;  ///< s_along = factor * length, so g_i = 0.61 at the ends
  double interaction_along_min_m = 0.3;
  double interaction_sigma_across_m = 0.5;

  /// @throws ConfigError naming the field and value.
  void validate() const;
};

/// The cost map of `scene` (cost in [0, 1], kMapSize x kMapSize, image order, robot frame).
/// Interactions naming an id not in the scene are ignored.
/// @throws ConfigError when params are invalid.
MapF gmmCostMap(const Scene& scene, const GmmParams& params = {});

/// Same, into `out` (resized only when needed).
void gmmCostMap(const Scene& scene, const GmmParams& params, MapF& out);

/// Cost of one robot-frame point (what gmmCostMap evaluates at each cell centre).
double gmmCostAt(const Scene& scene, const GmmParams& params, double x, double y);

/// Parameters of gmm-vel (above). Defaults: the two ROS layers' (factor 5, still below 0.1 m/s),
/// gmm's Gaussians and amplitude.
struct GmmVelParams {
  GmmParams gmm;
  double speed_factor = 5.0;     ///< front variance * (1 + speed_factor * |v|) [s/m]; >= 0
  double still_speed_mps = 0.1;  ///< below this speed a human's Gaussian is gmm's [m/s]; >= 0
  double amplitude = 1.0;        ///< the cost at a person's centre; (0, 1]

  /// @throws ConfigError naming the field and value.
  void validate() const;
};

/// The gmm-vel cost map of `scene` (the humans' vx, vy: robot frame, m/s); cost in [0, amplitude].
/// @throws ConfigError when params are invalid.
MapF gmmVelCostMap(const Scene& scene, const GmmVelParams& params = {});

/// Same, into `out` (resized only when needed).
void gmmVelCostMap(const Scene& scene, const GmmVelParams& params, MapF& out);

/// Cost of one robot-frame point under gmm-vel.
double gmmVelCostAt(const Scene& scene, const GmmVelParams& params, double x, double y);

}  // namespace sngnn2d::sim
