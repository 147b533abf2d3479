// The episode simulator: the robot, the standing humans, the walking humans (social force model
// plus an A* path to their goal around walls and objects), time and collisions.
//
//   sim::Simulator sim(world);
//   while (!done) { sim.step(sim::trackPath(sim.robot(), path, limits, tracker)); ... }
//
// One step of dt:
//   1. every walking human: new goal when it reached its goal (walker_goal_tolerance_m) or made no
//      progress for walker_stall_s; steering target = its path point walker_lookahead_m ahead;
//      social force from the other humans, the robot (as a moving person) and the walls and
//      object edges; integration with the hard wall constraint (social_force.hpp). All walkers
//      see the state at the start of the step.
//   2. the robot: stepRobot (controller.hpp); a step that would bring its disc within its radius
//      of a wall or an object footprint is refused (position kept, forward speed zeroed): the
//      robot never passes through walls or objects.
//   3. collisions: each onset of contact counts once: robot-wall/object (a refused step while not
//      already in contact) and robot-human (centre distance < robot radius + human radius, per
//      human). Humans do not block the robot; the contact is only counted.
//
// Walking humans' later goals come from their own random stream (streamSeed(seed, 1 + k)), so
// every method meets the same sequence of goals; their motion still reacts to the robot.
#pragma once

#include <memory>
#include <vector>

#include "sngnn2d/adapters/grid.hpp"
#include "sngnn2d/base/rng.hpp"
#include "sngnn2d/scene.hpp"
#include "sngnn2d/sim/controller.hpp"
#include "sngnn2d/sim/social_force.hpp"
#include "sngnn2d/sim/world.hpp"

namespace sngnn2d::sim {

struct SimOptions {
  double dt_s = 0.05;  ///< simulation step [s]; (0, 0.05]
  SocialForceParams social_force;
  RobotLimits robot;
  WorldOptions world;                    ///< clearances and speeds for the walkers' new goals
  double walker_goal_tolerance_m = 0.4;  ///< [m]
  double walker_stall_s = 8.0;           ///< [s] without 0.3 m of progress -> new goal
  double walker_lookahead_m = 0.6;       ///< [m] along its path
  double walker_planner_resolution_m = 0.1;

  /// @throws ConfigError naming the field and value.
  void validate() const;
};

struct CollisionCounts {
  int humans = 0;          ///< onsets of robot-human contact
  int walking_humans = 0;  ///< those of them with a walking human (included in humans)
  int obstacles = 0;       ///< onsets of robot-wall or robot-object contact
  int total() const { return humans + obstacles; }
};

class Simulator {
 public:
  /// @throws ConfigError for invalid options.
  explicit Simulator(const World& world, const SimOptions& options = {});
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Advances the world by options.dt_s with the robot commanded by `command`.
  void step(const VelocityCommand& command);

  double time() const { return time_; }
  const RobotState& robot() const { return robot_; }
  const std::vector<SimHuman>& humans() const { return humans_; }
  const World& world() const { return world_; }
  const SimOptions& options() const { return options_; }
  CollisionCounts collisions() const { return collisions_; }

  /// The robot-frame scene of the current state (what the methods see).
  Scene scene() const;
  /// The interaction segments of the current state (world frame).
  std::vector<Segment> interactionSegments() const;

 private:
  struct WalkerState;
  void planWalker(std::size_t k);
  bool drawWalkerGoal(std::size_t k);

  World world_;
  SimOptions options_;
  double time_ = 0.0;  ///< steps_ * dt (no accumulated rounding)
  long long steps_ = 0;
  RobotState robot_;
  std::vector<SimHuman> humans_;
  std::vector<Segment> walls_;
  std::vector<Segment> obstacle_edges_;  ///< walls plus object edges (social force)
  adapters::GridGeometry walker_geometry_;
  adapters::GridF walker_traversal_;
  std::vector<WalkerState> walkers_;       ///< one per walking human, same order
  std::vector<std::size_t> walker_index_;  ///< index into humans_ of each walker
  CollisionCounts collisions_;
  bool obstacle_contact_ = false;
  std::vector<bool> human_contact_;
};

}  // namespace sngnn2d::sim
