// Snapshots of the simulator's social-force walkers as dynamic scenes (issue 14, "Data"): the
// second source of moving people for the dynamic bootstrap, beside the generator's
// constant-velocity rooms (docs/dynamics.md, "Simulator snapshots").
//
// Each episode of each scenario type (world.hpp) runs in the Simulator with the robot following
// the straight line from its start to its goal (trackPath; a step into a wall or object is refused
// by the simulator, so the robot may stall there: the snapshots only need a robot pose, not a
// good path). From first_s on, every every_s seconds of simulated time, the robot-frame scene
// (Simulator::scene(): walls, people with their heading and velocity, objects, interactions) is
// kept when at least one walking human moves faster than min_speed_mps inside the 8 m x 8 m map
// around the robot. Walkers are steered by the social force model and their A* paths, so their
// velocities turn, slow down near others and stop at goals: what constant velocity does not do.
//
// Determinism: the snapshots depend only on the spec and the options (the worlds and the walkers'
// goals come from sngnn2d::Rng streams of the seeds).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sngnn2d/scene.hpp"
#include "sngnn2d/sim/simulator.hpp"

namespace sngnn2d::sim {

struct SnapshotSpec {
  std::vector<std::string> scenarios;  ///< scenario types; empty: every one of scenarioNames()
  int episodes = 50;                   ///< per scenario type; episode k uses seed + k; >= 1
  std::uint64_t seed = 1;
  double first_s = 1.0;        ///< first snapshot [s]: walkers start from rest; >= 0
  double every_s = 2.0;        ///< period [s]; > 0. 2 s: a walker moves about 2 m between two
                               ///< snapshots, so they are not near copies of each other
  double duration_s = 20.0;    ///< simulated time per episode [s]; > first_s
  double min_speed_mps = 0.1;  ///< a snapshot needs a walker above this speed in the map
  /// @throws ConfigError naming the field and value.
  void validate() const;
};

/// The snapshots, scenario by scenario, episode by episode, in time order. Each scene's
/// identifier is "sim-<scenario>-<seed>-<time in ds>" (e.g. "sim-crossing-7-30" at 3.0 s).
/// @throws ConfigError for an unusable spec, options or scenario name.
std::vector<Scene> walkerSnapshots(const SnapshotSpec& spec, const SimOptions& options = {});

}  // namespace sngnn2d::sim
