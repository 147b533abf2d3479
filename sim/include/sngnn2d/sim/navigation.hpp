// The navigation evaluation: methods, the control loop of one episode, batches of episodes.
//
// Control loop (docs/navigation.md draws it), every 1 / control_rate_hz seconds of simulated time:
//   1. scene  = the simulator's state in the robot frame (world.hpp, sceneInRobotFrame)
//   2. cost   = the method's 73 x 73 social cost map of the scene (cost = 1 - acceptability)
//   3. placed = adapters::placeInWorld(cost, robot pose, planner geometry)   (NaN beyond the map)
//   4. grid   = adapters::makePlannerGrid(placed, scene, robot pose, {inflation = robot radius +
//               inflation_margin_m, outside_room_lethal, unknown_cost = 0}), object footprints
//               inflated the same way set lethal
//   5. path   = A* (astar.hpp) from the robot to the goal, step cost
//               length * (1 + social_weight * m(social cost)), m = cost_mapping (linear by
//               default): social cost is a weight, never lethal
// and at every simulation step the path tracker (controller.hpp) drives the robot along the latest
// path. The episode ends when the robot is within goal_tolerance_m of the goal (reached) or at
// timeout_s. success = reached without any collision.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "sngnn2d/adapters/grid.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/sim/astar.hpp"
#include "sngnn2d/sim/controller.hpp"
#include "sngnn2d/sim/gmm.hpp"
#include "sngnn2d/sim/metrics.hpp"
#include "sngnn2d/sim/simulator.hpp"
#include "sngnn2d/sim/world.hpp"

namespace sngnn2d::sim {

/// A source of social cost maps: what distinguishes the compared methods.
class SocialCostSource {
 public:
  virtual ~SocialCostSource() = default;
  /// "sngnn2d", "gmm", "gmm-vel" or "plain".
  virtual std::string name() const = 0;
  /// Fills `cost` (kMapSize x kMapSize, image order, robot frame, values in [0, 1]) for `scene`
  /// and returns true; returns false when the method has no social layer (walls only).
  /// Must be safe to call from several threads at once.
  virtual bool socialCost(const Scene& scene, MapF& cost) const = 0;
};

/// Walls only: no social cost at all.
std::unique_ptr<SocialCostSource> makePlainMethod();
/// The Gaussian proxemics baseline (gmm.hpp).
std::unique_ptr<SocialCostSource> makeGmmMethod(const GmmParams& params = {});
/// The velocity-stretched Gaussian of the ROS social layers (gmm.hpp, gmmVelCostMap).
std::unique_ptr<SocialCostSource> makeGmmVelMethod(const GmmVelParams& params = {});
/// SNGNN-2D: cost = 1 - engine.infer(scene), reported as `name`. The engine must hold a 2d model
/// (static or velocity-aware: the engine builds the graph its model reads).
/// @throws ConfigError when the engine is null or its model is not a 2d model.
std::unique_ptr<SocialCostSource> makeSngnn2dMethod(std::shared_ptr<const Engine> engine,
                                                    std::string name = "sngnn2d");
/// "sngnn2d-rollout": the rollout baseline of a static SNGNN-2D (EngineOptions::rollout,
/// docs/dynamics.md): the model of `engine` (copied into an engine of its own, same limits) run
/// on the people's constant-velocity futures and combined with the teacher's rule.
/// @throws ConfigError when the engine is null or its model is not a static-schema 2d model.
std::unique_ptr<SocialCostSource> makeSngnn2dRolloutMethod(
    const std::shared_ptr<const Engine>& engine, const PredictionOptions& prediction = {});

/// The names makeMethod accepts, in the order the report runs them: "plain", "gmm", "gmm-vel",
/// "sngnn2d", "sngnn2d-dynamic", "sngnn2d-rollout".
const std::vector<std::string>& methodNames();

/// The method called `name`: "plain", "gmm" (default GmmParams), "gmm-vel" (default
/// GmmVelParams), "sngnn2d" (the 2d model of `engine`, static or velocity-aware),
/// "sngnn2d-rollout" (the rollout of `engine`'s static model) or "sngnn2d-dynamic" (the
/// velocity-aware model of `dynamic_engine`). Methods ignore the engines they do not use.
/// @throws ConfigError for another name, for a learned method whose engine is null or holds a
///         model of the wrong kind or graph schema; the message names the function and the value.
std::unique_ptr<SocialCostSource> makeMethod(
    std::string_view name, std::shared_ptr<const Engine> engine = nullptr,
    std::shared_ptr<const Engine> dynamic_engine = nullptr);

/// The engine of the sngnn2d method from a model file (`options.log` receives the engine's
/// warnings).
/// @throws ModelFileError when the file cannot be loaded or its model is not a 2d model (the
///         message names the path and the kind found); ConfigError when the engine refuses it.
std::shared_ptr<const Engine> loadNavigationEngine(const std::filesystem::path& model,
                                                   EngineOptions options = {});

/// Options of the control loop. Defaults are documented in docs/navigation.md.
struct NavOptions {
  SimOptions sim;                 ///< simulation step, robot limits, social force, ...
  double control_rate_hz = 10.0;  ///< replanning rate [Hz]; (0, 1 / sim.dt_s]
  double timeout_s = 60.0;        ///< [s]
  double goal_tolerance_m = 0.3;  ///< [m]
  double social_weight = 4.0;     ///< w in length * (1 + w * cost) [1]
  /// How a cell's social cost becomes the cost in the step cost: length * (1 + w * m(cost))
  /// (astar.hpp); linear (m(c) = c) by default.
  StepCostMapping cost_mapping;
  double planner_resolution_m = 0.1;  ///< world planner grid [m/cell]
  double inflation_margin_m = 0.1;    ///< added to the robot radius for walls and objects [m]
  adapters::Interpolation interpolation = adapters::Interpolation::Bilinear;
  TrackerOptions tracker;
  /// Metric thresholds; body_offset_m and robot_radius_m should be the robot radius and
  /// human_radius_m the humans' body radius (the defaults: 0.3 m and 0.25 m).
  MetricsOptions metrics{0.45, 1.2, 0.5, 0.3, 0.3, 0.25};
  bool keep_trajectory = true;  ///< fill EpisodeResult::robot_path / human_paths

  /// @throws ConfigError naming the field and value.
  void validate() const;
};

/// What one episode gave.
struct EpisodeResult {
  std::uint64_t seed = 0;
  std::string scenario;
  std::string method;
  EpisodeMetrics metrics;
  bool reached = false;  ///< within goal_tolerance_m before the timeout
  bool timeout = false;  ///< !reached
  bool success = false;  ///< reached and no collision
  CollisionCounts collisions;
  int plans = 0;                   ///< planning cycles
  int plan_failures = 0;           ///< cycles where A* found no path (the previous path is kept)
  double social_ms_mean = 0.0;     ///< mean time of step 2 above per cycle [ms]
  double plan_ms_mean = 0.0;       ///< mean time of steps 3 to 5 per cycle [ms]
  double straight_line_m = 0.0;    ///< start-goal distance [m]
  std::vector<Point2> robot_path;  ///< every simulation step (keep_trajectory)
  std::vector<std::vector<Point2>> human_paths;  ///< per human, every step (keep_trajectory)
};

/// Runs one episode of `world` with `method`.
/// @throws ConfigError for invalid options; whatever the method throws.
EpisodeResult runEpisode(const World& world, const SocialCostSource& method,
                         const NavOptions& options = {});

/// Episodes seed, seed + 1, ..., seed + episodes - 1 of one scenario with one method.
struct BatchSpec {
  std::string scenario = "A";
  int episodes = 50;
  std::uint64_t seed = 1;
  int jobs = 1;  ///< threads; results do not depend on it
  WorldOptions world;
};

/// Called after each finished episode (from the worker threads, serialised).
using ProgressCallback = std::function<void(const EpisodeResult&)>;

/// Runs a batch; result k is episode seed + k. Episodes run on min(jobs, episodes) threads
/// (base/parallel.hpp); `progress` is called once per episode, never two at once.
/// @throws ConfigError for invalid options or scenario; when episodes throw, every started
///         episode finishes, no new one starts, and the exception of the lowest-numbered failed
///         episode is rethrown (the same whatever the thread count).
std::vector<EpisodeResult> runBatch(const BatchSpec& spec, const SocialCostSource& method,
                                    const NavOptions& options = {},
                                    const ProgressCallback& progress = {});

}  // namespace sngnn2d::sim
