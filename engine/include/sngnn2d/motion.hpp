// Constant-velocity prediction of a scene's people, and the rule that folds maps of predicted
// scenes into one (issue 14, docs/dynamics.md). Two users share it, so that they compute the same
// formula:
//   - the dynamic teacher (training/teacher.hpp) samples SNGNN-1D on each predicted scene to make
//     the labels of the velocity-aware model;
//   - the rollout baseline (EngineOptions::rollout) runs a static SNGNN-2D on each predicted scene
//     at inference time, with no training.
//
// From a scene S0 whose humans stand at p_i and walk with v_i (robot frame, m/s), the predicted
// scenes S_t, t in PredictionOptions::times_s:
//   - Motion rules (predictedVelocities): humans linked by human-human interactions form a group
//     (connected components of the interaction graph) and move together with the group's mean
//     velocity; a group in which any member interacts with an object stands (velocity 0): people
//     busy with an object stay put. A human without links keeps its own velocity.
//   - Walls (predictScene): a group moves along p_i + v t until one of its members would come
//     within wall_margin_m of a room wall along its straight path; from then on the whole group
//     stays there (it stops together). Walls stop people from either side; a scene without a
//     room has no walls. People do not avoid each other, objects or the robot.
//   - Heading at t > 0: the direction of the (group) velocity when its speed is above
//     heading_min_speed_mps, else unchanged. At t = 0 every human is exactly as in S0.
// Objects and the room do not move.
//
// Combination (combinePredictedMaps), on acceptability maps A_t (1 = acceptable) of the S_t,
// through the disruption 1 - A:
//   A(x) = 1 - max_t w(t) (1 - A_t(x)),   w(t) = exp(-t / tau_s)
// computed as A(x) = min_t (1 - w(t) (1 - A_t(x))) in double, with the t = 0 term (w = 1) taken
// as A_0(x) itself. When no human moves every S_t equals S0 and the result is A_0 bit for bit.
//
// What this encodes: constant-velocity motion plus the static comfort of each predicted moment,
// discounted with time. It is not a human judgement of motion (SocNav1 rated static scenes only).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "sngnn2d/scene.hpp"
#include "sngnn2d/types.hpp"

namespace sngnn2d {

/// The prediction's settings. Checked by validate().
struct PredictionOptions {
  /// Prediction times [s], strictly increasing, the first 0. Default {0, 0.5, 1, 1.5, 2}: 2 s is
  /// about how far ahead a person walking at 1.4 m/s (2.8 m) still lies within the 4 m half-width
  /// of the map and a robot at 0.5 m/s must plan; 0.5 s steps are finer than a person's body
  /// (0.7 m at 1.4 m/s) so no position between two samples is skipped by much. The first time
  /// must be 0, so a scene's present counts fully and a standing scene keeps its static map.
  std::vector<double> times_s{0.0, 0.5, 1.0, 1.5, 2.0};
  /// Time constant of the discount w(t) = exp(-t / tau_s) [s]. Default 1.5 s: the place a
  /// person will reach in 2 s still weighs w = 0.26, in 1 s 0.51, so the near future matters
  /// and the far future fades (issue 14: "tau about 1.5 s"). Must be > 0.
  double tau_s = 1.5;
  /// Above this speed [m/s] a moving human's heading at t > 0 is its velocity's direction, below
  /// it the heading is kept. Default 0.1 m/s: slower than anyone walks (0.3 m/s is a slow
  /// shuffle), so it only filters noise in measured velocities. Must be >= 0.
  double heading_min_speed_mps = 0.1;
  /// How far from a wall a walking human stops [m]. Default 0.2 m: the generator's human is 0.3 m
  /// deep along its heading, so its centre stops when its front is about 5 cm from the wall.
  /// Must be >= 0.
  double wall_margin_m = 0.2;

  /// @throws ConfigError naming the field: times_s empty, longer than 64, not finite, not
  ///         strictly increasing or not starting at 0; tau_s not > 0; the others negative or not
  ///         finite.
  void validate() const;
};

/// Each human's velocity under the motion rules (see the top of this file), in the order of
/// scene.humans [m/s, robot frame]: the group mean for interaction groups, 0 for a group with an
/// object interaction. Interactions naming unknown ids are ignored.
std::vector<Point2> predictedVelocities(const Scene& scene);

/// The predicted scene S_t: humans moved with predictedVelocities under the wall rule, headings as
/// above, vx and vy set to the velocity used (0 for a group that has stopped at a wall by t).
/// The wall rule looks up to max(t, the last of options.times_s), so a group's stopping time is
/// the same for every t of the options.
/// Identifier, objects, room, interactions and score are copied.
/// @throws ConfigError when `options` are unusable or t is negative or not finite.
Scene predictScene(const Scene& scene, double t, const PredictionOptions& options = {});

/// The predicted scenes of every time of options.times_s, in order: out[k] equals
/// predictScene(scene, options.times_s[k], options), with the velocities and the wall stops
/// computed once for all of them. `out` is resized.
/// @throws ConfigError when `options` are unusable.
void predictScenes(const Scene& scene, const PredictionOptions& options, std::vector<Scene>& out);

/// True when the two scenes' humans are the same (ids, poses and velocities, exactly): a
/// predicted scene equal to an earlier one need not be evaluated again (standing people, a group
/// stopped at a wall). Objects and the room never move and are not compared.
bool sameHumans(const Scene& a, const Scene& b);
/// The index of the first of scenes[0..k) whose humans are those of scenes[k] (sameHumans), or k
/// when none is: its map can be reused.
std::size_t firstWithSameHumans(std::span<const Scene> scenes, std::size_t k);

/// The combination rule on maps already computed: out = min_k (1 - w(t_k) (1 - maps[k])), with
/// the term of t = 0 equal to maps[k] itself (see the top of this file). Each map kMapSize
/// squared; `out` is resized when needed.
/// @throws ConfigError when the sizes disagree or `options` are unusable.
void combinePredictedMaps(std::span<const MapF> maps, const PredictionOptions& options, MapF& out);

}  // namespace sngnn2d
