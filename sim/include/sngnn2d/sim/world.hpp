// The simulated world of one episode and the random scenario generator (docs/navigation.md,
// "Scenarios").
//
// Frame: a world frame, x and y in metres, yaw counter-clockwise from +x. Rooms are built with
// their bounding box's lower-left corner at the origin.
//
// What an episode holds:
//   room          a rectangle or an L (a rectangle minus a corner rectangle), sides of 3 to 10 m,
//                 counter-clockwise polygon
//   humans        standing humans (random pose; some in interacting pairs facing each other, some
//                 facing an object they interact with) followed by walking humans (moving between
//                 random goals at 0.5 to 1.2 m/s, steered by the social force model)
//   objects       tables, plants and laptops with a rectangular footprint; obstacles for the robot
//                 and the walking humans
//   interactions  human-human (the pair faces each other) and human-object
//   robot         start pose and goal inside the room, clear of walls, people and objects
//
// The walker scenarios (headon, crossing, overtake) lay out a corridor or a room around one
// walker whose path meets the robot's, plus standing people off both paths (generateWorld).
//
// Determinism: generateWorld(seed, ...) depends only on (seed, scenario, options); its random
// numbers come from sngnn2d::Rng (base/rng.hpp), whose output does not depend on the standard
// library.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sngnn2d/adapters/costmap.hpp"
#include "sngnn2d/scene.hpp"
#include "sngnn2d/sim/geometry.hpp"

namespace sngnn2d::sim {

enum class ObjectKind : std::uint8_t { Table, Plant, Laptop };
std::string toString(ObjectKind kind);

/// An object with a rectangular footprint: `length` along its yaw, `width` across [m].
struct SimObject {
  EntityId id = 0;
  ObjectKind kind = ObjectKind::Table;
  Point2 position = Point2::Zero();
  double yaw = 0.0;
  double length_m = 0.8;
  double width_m = 1.2;
  /// Footprint corners, counter-clockwise [m].
  std::vector<Point2> footprint() const;
  /// Radius of the circle around the centre that holds the footprint [m].
  double boundingRadius() const;
};

/// A human: standing (fixed pose) or walking (steered by the social force model).
struct SimHuman {
  EntityId id = 0;
  Point2 position = Point2::Zero();
  Point2 velocity = Point2::Zero();  ///< [m/s]
  double yaw = 0.0;                  ///< heading [rad]
  bool walking = false;
  double desired_speed = 0.0;    ///< walking humans: v0 [m/s]
  Point2 goal = Point2::Zero();  ///< walking humans: current goal [m]
};

/// An interaction between two entities (human-human or human-object), by id.
struct InteractionPair {
  EntityId a = 0;
  EntityId b = 0;
};

/// One episode's world, as generated (initial state).
struct World {
  std::uint64_t seed = 0;
  std::string scenario;  ///< a name of scenarioNames() or "custom"
  bool l_shaped = false;
  std::vector<Point2> room;      ///< counter-clockwise polygon [m]
  std::vector<SimHuman> humans;  ///< standing humans first, then walking humans
  std::vector<SimObject> objects;
  std::vector<InteractionPair> interactions;
  Point2 robot_start = Point2::Zero();
  double robot_start_yaw = 0.0;
  Point2 robot_goal = Point2::Zero();

  std::vector<Segment> walls() const { return polygonEdges(room); }
};

/// How a scenario type lays its world out.
enum class ScenarioLayout : std::uint8_t {
  Room,      ///< S_A, S_B, S_C: a random room, random people, objects, walkers between random goals
  HeadOn,    ///< a 2 m wide corridor; a walker comes towards the robot along it
  Crossing,  ///< a room; a walker crosses the robot's start-goal line at 90 degrees
  Overtake,  ///< a wide corridor; a slower walker ahead walks the robot's way
};

/// A scenario type: the three of the protocol and the three walker scenarios.
struct ScenarioSpec {
  std::string name;  ///< "A", "B", "C", "headon", "crossing", "overtake" (or "custom")
  int standing = 0;
  int walking = 0;
  ScenarioLayout layout = ScenarioLayout::Room;
};

/// S_A: 2 standing, 1 walking; S_B: 4 standing, 2 walking; S_C: 5 standing, 3 walking (all
/// ScenarioLayout::Room); "headon": 1 standing, 1 walking; "crossing": 2 standing, 1 walking;
/// "overtake": 1 standing, 1 walking (docs/navigation.md, "Walker scenarios").
/// @throws ConfigError for any other name (the message names it).
ScenarioSpec scenarioSpec(const std::string& name);

/// Every name scenarioSpec accepts, protocol types first: A, B, C, headon, crossing, overtake.
const std::vector<std::string>& scenarioNames();

/// Parameters of the generator. Defaults are ours (the paper does not give them); they are listed
/// in docs/navigation.md.
struct WorldOptions {
  double room_side_min_m = 3.0;  ///< each outer side uniform in [min, max] [m]
  double room_side_max_m = 10.0;
  double l_shape_probability = 0.5;      ///< otherwise a rectangle
  double l_arm_min_m = 1.5;              ///< narrowest part of an L room [m]
  double l_notch_min_m = 1.0;            ///< smallest side of the removed corner [m]
  double wall_clearance_m = 0.5;         ///< entity centres at least this far from walls [m]
  double walker_wall_clearance_m = 0.8;  ///< walking humans' starts and goals [m]
  double entity_spacing_m = 0.3;         ///< gap between bounding circles of unrelated entities [m]
  double human_radius_m = 0.25;          ///< body radius of a human [m]
  double pair_probability = 0.35;        ///< a standing human starts a facing pair
  double pair_distance_min_m = 1.0;      ///< distance between the pair's centres [m]
  double pair_distance_max_m = 1.8;
  double object_probability = 0.35;  ///< a standing human interacts with an object
  double object_gap_min_m = 0.15;    ///< gap between the human's body and the object [m]
  double object_gap_max_m = 0.6;
  int extra_objects_max = 2;          ///< 0..max objects nobody interacts with
  double walker_speed_min_mps = 0.5;  ///< walking humans' desired speed [m/s]
  double walker_speed_max_mps = 1.2;
  double walker_goal_min_distance_m = 2.0;
  double robot_wall_clearance_m = 0.6;  ///< robot start and goal from walls [m]
  double robot_entity_clearance_m =
      1.0;                        ///< robot start and goal from people / object footprints [m]
  double start_goal_min_m = 3.0;  ///< start-goal distance at least min(this, 0.6 * diagonal)
  /// Inflation of the grid the start-goal connection is checked on: the robot radius plus the
  /// planner's margin (NavOptions) [m].
  double robot_planner_inflation_m = 0.4;
  int max_attempts = 500;  ///< draws per entity before the layout is redrawn

  // The walker scenarios (headon, crossing, overtake; docs/navigation.md). Ours.
  double corridor_width_m = 2.0;           ///< headon: the corridor's width [m]
  double corridor_path_min_m = 5.0;        ///< headon: robot start-goal distance [m]
  double corridor_path_max_m = 8.0;        ///<   (overtake: 2 m more, to leave room to pass)
  double corridor_end_min_m = 2.3;         ///< corridor beyond the robot's start and goal [m]
  double corridor_end_max_m = 3.0;         ///<   (room for the standing people there)
  double overtake_width_min_m = 2.5;       ///< overtake: corridor width [m], wide enough for
  double overtake_width_max_m = 3.5;       ///<   the robot (0.6 m) to pass a walker
  double overtake_speed_min_mps = 0.3;     ///< overtake: walker's desired speed [m/s], below
  double overtake_speed_max_mps = 0.4;     ///<   the robot's 0.5 m/s so that it can pass
  double crossing_path_min_m = 4.0;        ///< crossing: robot start-goal distance [m]
  double crossing_path_max_m = 6.0;        ///<   (uniform between the two)
  double crossing_speed_max_mps = 1.0;     ///< crossing: walker speed from walker_speed_min_mps
  double crossing_timing_jitter_s = 1.0;   ///< crossing: +- on the walker's arrival time [s]
  double robot_nominal_speed_mps = 0.5;    ///< RobotLimits::max_speed_mps, for the timing
  double robot_nominal_accel_mps2 = 0.5;   ///< RobotLimits::max_accel_mps2, for the timing
  double lateral_jitter_m = 0.2;           ///< corridors: +- on the lines' ends across [m]
  double robot_yaw_jitter_rad = 0.3;       ///< +- on the robot's initial heading to its goal
  double standing_path_clearance_m = 1.0;  ///< standing people from every start-goal line [m]
  /// crossing: a walker starting from rest lags about v0 * tau behind v0 t (the social force's
  /// relaxation time tau, 0.5 s), so it starts this much time's walk closer: v0 (t - lag) [s].
  double walker_start_lag_s = 0.5;

  /// @throws ConfigError naming the field and value.
  void validate() const;
};

/// Draws the world of episode `seed` for `scenario`. The robot's goal is reachable from its start
/// around walls and objects (checked with the robot's planner grid, see navigation.hpp).
/// @throws ConfigError for invalid options; std::runtime_error if no layout fits in
///         max_attempts * 20 tries (only with unusable options).
World generateWorld(std::uint64_t seed, const ScenarioSpec& scenario,
                    const WorldOptions& options = {});

/// The robot-frame Scene the methods see: every human (with its velocity), every object, the
/// room and the interactions, expressed relative to the robot at (x, y) with heading yaw
/// (docs/conventions.md: x forward, y left). Ids are the world's.
Scene sceneInRobotFrame(const std::vector<Point2>& room, const std::vector<SimHuman>& humans,
                        const std::vector<SimObject>& objects,
                        const std::vector<InteractionPair>& interactions, const Point2& robot,
                        double robot_yaw);

/// The room as map_server would publish its static map (ROS conventions, adapters::OccupancyGrid):
/// cells of `resolution_m` over the room's bounding box plus 1 m, free (0) inside the polygon,
/// occupied (100) within `wall_m` outside it, unknown (-1) beyond; frame "map"; objects are not
/// drawn (a static map holds the walls). For examples/ros2_robot and the ROS 2 input tests.
adapters::OccupancyGrid roomOccupancyGrid(const std::vector<Point2>& room,
                                          double resolution_m = 0.05, double wall_m = 0.3);

/// The segments of every interaction (from one entity's centre to the other's) [m].
std::vector<Segment> interactionSegments(const std::vector<SimHuman>& humans,
                                         const std::vector<SimObject>& objects,
                                         const std::vector<InteractionPair>& interactions);

}  // namespace sngnn2d::sim
