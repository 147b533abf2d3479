#include "sngnn2d/sim/navigation.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>

#include "sngnn2d/adapters/planner_grid.hpp"
#include "sngnn2d/adapters/world.hpp"
#include "sngnn2d/base/check.hpp"
#include "sngnn2d/base/parallel.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/model.hpp"
#include "sngnn2d/sim/planner.hpp"

namespace sngnn2d::sim {
namespace {

class PlainMethod final : public SocialCostSource {
 public:
  std::string name() const override { return "plain"; }
  bool socialCost(const Scene&, MapF&) const override { return false; }
};

class GmmMethod final : public SocialCostSource {
 public:
  explicit GmmMethod(const GmmParams& params) : params_(params) { params_.validate(); }
  std::string name() const override { return "gmm"; }
  bool socialCost(const Scene& scene, MapF& cost) const override {
    gmmCostMap(scene, params_, cost);
    return true;
  }

 private:
  GmmParams params_;
};

class GmmVelMethod final : public SocialCostSource {
 public:
  explicit GmmVelMethod(const GmmVelParams& params) : params_(params) { params_.validate(); }
  std::string name() const override { return "gmm-vel"; }
  bool socialCost(const Scene& scene, MapF& cost) const override {
    gmmVelCostMap(scene, params_, cost);
    return true;
  }

 private:
  GmmVelParams params_;
};

class Sngnn2dMethod final : public SocialCostSource {
 public:
  Sngnn2dMethod(std::shared_ptr<const Engine> engine, std::string name)
      : engine_(std::move(engine)), name_(std::move(name)) {
    if (!engine_) throw ConfigError("makeSngnn2dMethod: engine is null");
    if (engine_->header().kind != ModelKind::Map2D) {
      throw ConfigError("makeSngnn2dMethod: the model is a " + toString(engine_->header().kind) +
                        " model; navigation needs a 2d model");
    }
  }
  std::string name() const override { return name_; }
  bool socialCost(const Scene& scene, MapF& cost) const override {
    engine_->infer(scene, cost);
    cost = (1.0F - cost.array()).matrix();  // docs/conventions.md: cost = 1 - acceptability
    return true;
  }

 private:
  std::shared_ptr<const Engine> engine_;
  std::string name_;
};

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

std::unique_ptr<SocialCostSource> makePlainMethod() {
  return std::make_unique<PlainMethod>();
}
std::unique_ptr<SocialCostSource> makeGmmMethod(const GmmParams& params) {
  return std::make_unique<GmmMethod>(params);
}
std::unique_ptr<SocialCostSource> makeGmmVelMethod(const GmmVelParams& params) {
  return std::make_unique<GmmVelMethod>(params);
}
std::unique_ptr<SocialCostSource> makeSngnn2dMethod(std::shared_ptr<const Engine> engine,
                                                    std::string name) {
  return std::make_unique<Sngnn2dMethod>(std::move(engine), std::move(name));
}

std::unique_ptr<SocialCostSource> makeSngnn2dRolloutMethod(
    const std::shared_ptr<const Engine>& engine, const PredictionOptions& prediction) {
  if (!engine) throw ConfigError("makeSngnn2dRolloutMethod: engine is null");
  EngineOptions options = engine->options();
  options.rollout = prediction;
  try {  // the engine refuses a 1d or velocity-aware model, with the reason
    return makeSngnn2dMethod(std::make_shared<const Engine>(engine->model(), std::move(options)),
                             "sngnn2d-rollout");
  } catch (const ConfigError& e) {
    throw ConfigError(std::string("makeSngnn2dRolloutMethod: ") + e.what());
  }
}

const std::vector<std::string>& methodNames() {
  static const std::vector<std::string> names = {
      "plain", "gmm", "gmm-vel", "sngnn2d", "sngnn2d-dynamic", "sngnn2d-rollout"};
  return names;
}

std::unique_ptr<SocialCostSource> makeMethod(std::string_view name,
                                             std::shared_ptr<const Engine> engine,
                                             std::shared_ptr<const Engine> dynamic_engine) {
  if (name == "plain") return makePlainMethod();
  if (name == "gmm") return makeGmmMethod();
  if (name == "gmm-vel") return makeGmmVelMethod();
  if (name == "sngnn2d" || name == "sngnn2d-rollout") {
    if (!engine) {
      throw ConfigError("makeMethod: method '" + std::string(name) +
                        "' needs an engine (a 2d model)");
    }
    return name == "sngnn2d" ? makeSngnn2dMethod(std::move(engine))
                             : makeSngnn2dRolloutMethod(engine);
  }
  if (name == "sngnn2d-dynamic") {
    if (!dynamic_engine) {
      throw ConfigError(
          "makeMethod: method 'sngnn2d-dynamic' needs an engine with a velocity-aware 2d model");
    }
    if (dynamic_engine->header().graph_schema != static_cast<int>(GraphSchema::Dynamic)) {
      throw ConfigError("makeMethod: method 'sngnn2d-dynamic' needs a model of graph schema " +
                        describeGraphSchema(static_cast<int>(GraphSchema::Dynamic)) + "; model '" +
                        dynamic_engine->header().name + "' reads schema " +
                        describeGraphSchema(dynamic_engine->header().graph_schema));
    }
    return makeSngnn2dMethod(std::move(dynamic_engine), "sngnn2d-dynamic");
  }
  throw ConfigError("makeMethod: method = '" + std::string(name) +
                    "' must be plain, gmm, gmm-vel, sngnn2d, sngnn2d-dynamic or sngnn2d-rollout");
}

std::shared_ptr<const Engine> loadNavigationEngine(const std::filesystem::path& model,
                                                   EngineOptions options) {
  Model loaded = loadModel(model);
  if (loaded.header.kind != ModelKind::Map2D) {
    throw ModelFileError("loadNavigationEngine: " + model.string() + " is a " +
                         toString(loaded.header.kind) + " model; navigation needs a 2d model");
  }
  return std::make_shared<const Engine>(std::move(loaded), std::move(options));
}

void NavOptions::validate() const {
  sim.validate();
  tracker.validate();
  metrics.validate();
  constexpr const char* kWhere = "NavOptions::validate";
  check::that(std::isfinite(control_rate_hz) && control_rate_hz > 0.0 &&
                  control_rate_hz <= 1.0 / sim.dt_s + 1e-9,
              kWhere, "control_rate_hz", control_rate_hz, "must be in (0, 1 / sim.dt_s]");
  check::positive(timeout_s, kWhere, "timeout_s");
  check::positive(goal_tolerance_m, kWhere, "goal_tolerance_m");
  check::nonNegative(social_weight, kWhere, "social_weight");
  check::that(std::isfinite(planner_resolution_m) && planner_resolution_m > 0.0 &&
                  planner_resolution_m <= 0.5,
              kWhere, "planner_resolution_m", planner_resolution_m, "must be in (0, 0.5]");
  check::nonNegative(inflation_margin_m, kWhere, "inflation_margin_m");
  cost_mapping.validate();
}

EpisodeResult runEpisode(const World& world, const SocialCostSource& method,
                         const NavOptions& options) {
  options.validate();
  EpisodeResult result;
  result.seed = world.seed;
  result.scenario = world.scenario;
  result.method = method.name();
  result.straight_line_m = (world.robot_goal - world.robot_start).norm();

  Simulator sim(world, options.sim);
  const double inflation = options.sim.robot.radius_m + options.inflation_margin_m;
  const adapters::GridGeometry geometry = plannerGeometry(world.room, options.planner_resolution_m);
  adapters::GridF object_mask = adapters::GridF::Zero(geometry.height, geometry.width);
  addObstacles(object_mask, geometry, world.objects, inflation);
  adapters::PlannerGridOptions po;
  po.inflation_radius_m = inflation;
  po.outside_room_lethal = true;
  po.unknown_cost = 0.0F;  // beyond the 8 m map: no social information, no social cost
  po.validate();
  adapters::CostGrid zero{geometry, adapters::GridF::Zero(geometry.height, geometry.width)};
  const AStarOptions astar_options{options.social_weight, options.planner_resolution_m};

  std::vector<TrajectorySample> samples;
  auto record = [&] {
    TrajectorySample s;
    s.t = sim.time();
    s.robot = sim.robot().position;
    s.yaw = sim.robot().yaw;
    s.robot_velocity = sim.robot().v * headingVector(sim.robot().yaw);
    s.humans.reserve(sim.humans().size());
    s.human_velocities.reserve(sim.humans().size());
    s.human_walking.reserve(sim.humans().size());
    for (const SimHuman& h : sim.humans()) {
      s.humans.push_back(h.position);
      s.human_velocities.push_back(h.velocity);
      s.human_walking.push_back(h.walking);
    }
    s.interactions = sim.interactionSegments();
    samples.push_back(std::move(s));
    if (options.keep_trajectory) {
      result.robot_path.push_back(sim.robot().position);
      result.human_paths.resize(sim.humans().size());
      for (std::size_t k = 0; k < sim.humans().size(); ++k) {
        result.human_paths[k].push_back(sim.humans()[k].position);
      }
    }
  };
  record();

  const double period = 1.0 / options.control_rate_hz;
  double next_plan = 0.0;
  std::vector<Point2> path;
  MapF cost(kMapSize, kMapSize);
  adapters::CostGrid placed;
  double social_ms = 0.0, plan_ms = 0.0;
  const double eps = 1e-9;
  while (true) {
    if ((sim.robot().position - world.robot_goal).norm() < options.goal_tolerance_m) {
      result.reached = true;
      break;
    }
    if (sim.time() >= options.timeout_s - eps) break;
    if (sim.time() >= next_plan - eps) {
      next_plan += period;
      const RobotState& r = sim.robot();
      const adapters::Pose2D pose{r.position.x(), r.position.y(), r.yaw};
      const Scene scene = sim.scene();
      auto t0 = std::chrono::steady_clock::now();
      const bool social = method.socialCost(scene, cost);
      social_ms += msSince(t0);
      t0 = std::chrono::steady_clock::now();
      if (social) {
        adapters::placeInWorld(cost, pose, geometry, options.interpolation, placed);
      }
      adapters::PlannerGrid grid =
          adapters::makePlannerGrid(social ? placed : zero, scene, pose, po);
      constexpr float kInf = std::numeric_limits<float>::infinity();
      grid.traversal = (object_mask.array() > 0.0F).select(kInf, grid.traversal.array()).matrix();
      if (options.cost_mapping.kind != StepCostMapping::Kind::Linear) {
        grid.traversal = grid.traversal.unaryExpr(
            [&](float c) { return static_cast<float>(options.cost_mapping.apply(c)); });
      }
      auto planned =
          planPath(grid.traversal, geometry, r.position, world.robot_goal, astar_options);
      plan_ms += msSince(t0);
      ++result.plans;
      if (planned) {
        path = std::move(*planned);
      } else {
        ++result.plan_failures;
      }
    }
    const VelocityCommand cmd =
        path.empty() ? VelocityCommand{}
                     : trackPath(sim.robot(), path, options.sim.robot, options.tracker);
    sim.step(cmd);
    record();
  }
  result.timeout = !result.reached;
  result.collisions = sim.collisions();
  result.success = result.reached && result.collisions.total() == 0;
  result.metrics = computeMetrics(samples, options.metrics);
  if (result.plans > 0) {
    result.social_ms_mean = social_ms / result.plans;
    result.plan_ms_mean = plan_ms / result.plans;
  }
  return result;
}

std::vector<EpisodeResult> runBatch(const BatchSpec& spec, const SocialCostSource& method,
                                    const NavOptions& options, const ProgressCallback& progress) {
  options.validate();
  // One set of world options for the layout and for the walkers' later goals; the reachability
  // check uses the robot's own inflation.
  WorldOptions world_options = spec.world;
  world_options.robot_planner_inflation_m = options.sim.robot.radius_m + options.inflation_margin_m;
  world_options.validate();
  NavOptions nav = options;
  nav.sim.world = world_options;
  const ScenarioSpec scenario = scenarioSpec(spec.scenario);
  check::that(spec.episodes >= 0, "runBatch", "episodes", spec.episodes, "must be >= 0");
  check::that(spec.jobs >= 1, "runBatch", "jobs", spec.jobs, "must be >= 1");
  std::vector<EpisodeResult> results(static_cast<std::size_t>(spec.episodes));
  std::mutex mutex;  // serialises the progress calls
  parallelFor(spec.jobs, results.size(), [&](int /*worker*/, std::size_t k) {
    const World world = generateWorld(spec.seed + k, scenario, world_options);
    results[k] = runEpisode(world, method, nav);
    if (progress) {
      std::lock_guard<std::mutex> lock(mutex);
      progress(results[k]);
    }
  });
  return results;
}

}  // namespace sngnn2d::sim
