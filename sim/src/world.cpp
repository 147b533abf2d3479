#include "sngnn2d/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/base/geometry.hpp"
#include "sngnn2d/base/rng.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/sim/planner.hpp"

namespace sngnn2d::sim {

std::string toString(ObjectKind kind) {
  switch (kind) {
    case ObjectKind::Table:
      return "table";
    case ObjectKind::Plant:
      return "plant";
    case ObjectKind::Laptop:
      return "laptop";
  }
  return "object";
}

std::vector<Point2> SimObject::footprint() const {
  return rectangleCorners(position, yaw, length_m, width_m);
}

double SimObject::boundingRadius() const {
  return 0.5 * std::hypot(length_m, width_m);
}

ScenarioSpec scenarioSpec(const std::string& name) {
  if (name == "A") return {"A", 2, 1, ScenarioLayout::Room};
  if (name == "B") return {"B", 4, 2, ScenarioLayout::Room};
  if (name == "C") return {"C", 5, 3, ScenarioLayout::Room};
  if (name == "headon") return {"headon", 1, 1, ScenarioLayout::HeadOn};
  if (name == "crossing") return {"crossing", 2, 1, ScenarioLayout::Crossing};
  if (name == "overtake") return {"overtake", 1, 1, ScenarioLayout::Overtake};
  throw ConfigError("scenarioSpec: scenario = '" + name +
                    "' must be A, B, C, headon, crossing or overtake");
}

const std::vector<std::string>& scenarioNames() {
  static const std::vector<std::string> names = {"A", "B", "C", "headon", "crossing", "overtake"};
  return names;
}

void WorldOptions::validate() const {
  constexpr const char* kWhere = "WorldOptions::validate";
  // `field` = v is finite and >= bound (`bound_name` in the message).
  const auto atLeast = [&](double v, double bound, std::string_view bound_name,
                           std::string_view field) {
    check::that(std::isfinite(v) && v >= bound, kWhere, field, v,
                "must be finite and >= " + std::string(bound_name));
  };
  check::positive(room_side_min_m, kWhere, "room_side_min_m");
  atLeast(room_side_max_m, room_side_min_m, "room_side_min_m", "room_side_max_m");
  check::inRange(l_shape_probability, 0.0, 1.0, kWhere, "l_shape_probability");
  check::positive(l_arm_min_m, kWhere, "l_arm_min_m");
  check::positive(l_notch_min_m, kWhere, "l_notch_min_m");
  check::that(l_arm_min_m + l_notch_min_m <= room_side_min_m, kWhere, "l_arm_min_m + l_notch_min_m",
              l_arm_min_m + l_notch_min_m, "must not exceed room_side_min_m");
  check::nonNegative(wall_clearance_m, kWhere, "wall_clearance_m");
  check::nonNegative(walker_wall_clearance_m, kWhere, "walker_wall_clearance_m");
  check::nonNegative(entity_spacing_m, kWhere, "entity_spacing_m");
  check::positive(human_radius_m, kWhere, "human_radius_m");
  check::inRange(pair_probability, 0.0, 1.0, kWhere, "pair_probability");
  check::inRange(object_probability, 0.0, 1.0, kWhere, "object_probability");
  check::positive(pair_distance_min_m, kWhere, "pair_distance_min_m");
  check::that(pair_distance_max_m >= pair_distance_min_m, kWhere, "pair_distance_max_m",
              pair_distance_max_m, "must be >= pair_distance_min_m");
  check::nonNegative(object_gap_min_m, kWhere, "object_gap_min_m");
  check::that(object_gap_max_m >= object_gap_min_m, kWhere, "object_gap_max_m", object_gap_max_m,
              "must be >= object_gap_min_m");
  check::that(extra_objects_max >= 0, kWhere, "extra_objects_max", extra_objects_max,
              "must be >= 0");
  check::positive(walker_speed_min_mps, kWhere, "walker_speed_min_mps");
  check::that(walker_speed_max_mps >= walker_speed_min_mps, kWhere, "walker_speed_max_mps",
              walker_speed_max_mps, "must be >= walker_speed_min_mps");
  check::nonNegative(walker_goal_min_distance_m, kWhere, "walker_goal_min_distance_m");
  check::nonNegative(robot_wall_clearance_m, kWhere, "robot_wall_clearance_m");
  check::nonNegative(robot_entity_clearance_m, kWhere, "robot_entity_clearance_m");
  check::nonNegative(start_goal_min_m, kWhere, "start_goal_min_m");
  check::nonNegative(robot_planner_inflation_m, kWhere, "robot_planner_inflation_m");
  check::that(max_attempts >= 1, kWhere, "max_attempts", max_attempts, "must be >= 1");
  // The walker scenarios. A corridor must leave the walker its wall clearance on its line.
  atLeast(corridor_width_m, 2.0 * walker_wall_clearance_m, "2 * walker_wall_clearance_m",
          "corridor_width_m");
  check::positive(corridor_path_min_m, kWhere, "corridor_path_min_m");
  atLeast(corridor_path_max_m, corridor_path_min_m, "corridor_path_min_m", "corridor_path_max_m");
  check::positive(corridor_end_min_m, kWhere, "corridor_end_min_m");
  atLeast(corridor_end_max_m, corridor_end_min_m, "corridor_end_min_m", "corridor_end_max_m");
  atLeast(overtake_width_min_m, 2.0 * walker_wall_clearance_m, "2 * walker_wall_clearance_m",
          "overtake_width_min_m");
  atLeast(overtake_width_max_m, overtake_width_min_m, "overtake_width_min_m",
          "overtake_width_max_m");
  check::positive(overtake_speed_min_mps, kWhere, "overtake_speed_min_mps");
  atLeast(overtake_speed_max_mps, overtake_speed_min_mps, "overtake_speed_min_mps",
          "overtake_speed_max_mps");
  check::positive(crossing_path_min_m, kWhere, "crossing_path_min_m");
  atLeast(crossing_path_max_m, crossing_path_min_m, "crossing_path_min_m", "crossing_path_max_m");
  atLeast(crossing_speed_max_mps, walker_speed_min_mps, "walker_speed_min_mps",
          "crossing_speed_max_mps");
  check::nonNegative(crossing_timing_jitter_s, kWhere, "crossing_timing_jitter_s");
  check::positive(robot_nominal_speed_mps, kWhere, "robot_nominal_speed_mps");
  check::positive(robot_nominal_accel_mps2, kWhere, "robot_nominal_accel_mps2");
  check::nonNegative(lateral_jitter_m, kWhere, "lateral_jitter_m");
  check::nonNegative(robot_yaw_jitter_rad, kWhere, "robot_yaw_jitter_rad");
  check::nonNegative(standing_path_clearance_m, kWhere, "standing_path_clearance_m");
  check::nonNegative(walker_start_lag_s, kWhere, "walker_start_lag_s");
}

namespace {

/// A placed entity's circle, for spacing checks.
struct Disc {
  Point2 centre;
  double radius;
};

/// Step 1: the room polygon, counter-clockwise, its bounding box's lower-left corner at the
/// origin. Draws: width, height, whether an L; for an L the notch's two sides and its corner.
std::vector<Point2> drawRoom(Rng& rng, const WorldOptions& opt, bool& l_shaped) {
  const double w = rng.uniform(opt.room_side_min_m, opt.room_side_max_m);
  const double h = rng.uniform(opt.room_side_min_m, opt.room_side_max_m);
  l_shaped = rng.bernoulli(opt.l_shape_probability);
  if (!l_shaped) return {{0, 0}, {w, 0}, {w, h}, {0, h}};
  auto cut = [&](double side) {
    const double lo = std::max(opt.l_notch_min_m, 0.3 * side);
    const double hi = std::max(lo, std::min(0.6 * side, side - opt.l_arm_min_m));
    return rng.uniform(lo, hi);
  };
  const double cw = cut(w);
  const double ch = cut(h);
  const int corner = rng.uniformInt(4);  // which corner is removed
  switch (corner) {
    case 0:  // lower-left
      return {{cw, 0}, {w, 0}, {w, h}, {0, h}, {0, ch}, {cw, ch}};
    case 1:  // lower-right
      return {{0, 0}, {w - cw, 0}, {w - cw, ch}, {w, ch}, {w, h}, {0, h}};
    case 2:  // upper-right
      return {{0, 0}, {w, 0}, {w, h - ch}, {w - cw, h - ch}, {w - cw, h}, {0, h}};
    default:  // upper-left
      return {{0, 0}, {w, 0}, {w, h}, {cw, h}, {cw, h - ch}, {0, h - ch}};
  }
}

/// An object of a random kind (one draw) with that kind's footprint size; pose left to the caller.
SimObject makeObject(Rng& rng, EntityId id) {
  SimObject o;
  o.id = id;
  const int k = rng.uniformInt(3);
  o.kind = static_cast<ObjectKind>(k);
  switch (o.kind) {
    case ObjectKind::Table:
      o.length_m = 0.8;
      o.width_m = 1.2;
      break;
    case ObjectKind::Plant:
      o.length_m = 0.5;
      o.width_m = 0.5;
      break;
    case ObjectKind::Laptop:
      o.length_m = 0.3;
      o.width_m = 0.4;
      break;
  }
  return o;
}

/// The placement steps after the room (2 to 5), in the order drawLayout calls them. Every step
/// tries up to opt.max_attempts random positions; a step that returns false means the layout
/// did not fit and the whole layout is redrawn (the draws made so far stay consumed, so a seed
/// still gives one world).
class Placement {
 public:
  Placement(Rng& rng, const WorldOptions& opt, World& world)
      : rng_(rng), opt_(opt), world_(world), walls_(polygonEdges(world.room)) {
    lo_ = hi_ = world.room.front();
    for (const Point2& p : world.room) {
      lo_ = lo_.cwiseMin(p);
      hi_ = hi_.cwiseMax(p);
    }
  }

  /// Step 2: `count` standing humans. For each new group one draw picks: with pair_probability
  /// (when two or more remain) a facing pair, with object_probability a human facing an object,
  /// otherwise a lone human.
  bool standingHumans(int count) {
    while (count > 0) {
      const double u = rng_.uniform01();
      if (count >= 2 && u < opt_.pair_probability) {
        if (!facingPair()) return false;
        count -= 2;
      } else if (u < opt_.pair_probability + opt_.object_probability) {
        if (!humanWithObject()) return false;
        count -= 1;
      } else {
        if (!loneHuman()) return false;
        count -= 1;
      }
    }
    return true;
  }

  /// Step 3: 0 to extra_objects_max objects nobody interacts with; one that does not fit is left
  /// out (never a reason to redraw).
  void extraObjects() {
    const int extra = rng_.uniformInt(opt_.extra_objects_max + 1);
    for (int k = 0; k < extra; ++k) {
      SimObject o = makeObject(rng_, 0);
      for (int t = 0; t < opt_.max_attempts; ++t) {
        o.position = randomPoint();
        o.yaw = rng_.uniform(-std::numbers::pi, std::numbers::pi);
        if (!footprintInRoom(o.footprint()) || !spaced(o.position, o.boundingRadius())) continue;
        addObject(o);
        break;
      }
    }
  }

  /// Step 4: `count` walking humans, each a start and a first goal; their later goals come from
  /// each walker's own stream (simulator.hpp).
  bool walkingHumans(int count) {
    for (int k = 0; k < count; ++k) {
      if (!walkingHuman()) return false;
    }
    return true;
  }

  /// Step 5: the robot's start and goal, clear of walls, people and object footprints, far enough
  /// apart and connected on the robot's planner grid; then its initial heading.
  bool robot() {
    const double diagonal = (hi_ - lo_).norm();
    const double min_sg = std::min(opt_.start_goal_min_m, 0.6 * diagonal);
    const adapters::GridGeometry geometry = plannerGeometry(world_.room, kReachResolutionM);
    const adapters::GridF traversal =
        staticTraversal(world_.room, world_.objects, geometry, opt_.robot_planner_inflation_m);
    for (int t = 0; t < opt_.max_attempts; ++t) {
      const Point2 s = randomPoint();
      const Point2 g = randomPoint();
      if ((s - g).norm() < min_sg || !robotClear(s) || !robotClear(g)) continue;
      if (!reachable(traversal, geometry, s, g)) continue;
      world_.robot_start = s;
      world_.robot_goal = g;
      world_.robot_start_yaw = rng_.uniform(-std::numbers::pi, std::numbers::pi);
      return true;
    }
    return false;
  }

  /// The walker scenarios' standing human: a uniform point at least wall_clearance_m from the
  /// walls, spaced from everything placed, robot_entity_clearance_m from the robot's start and goal
  /// (set before) and standing_path_clearance_m from every segment of `lines`; uniform heading.
  bool standingOffLines(const std::vector<Segment>& lines) {
    for (int t = 0; t < opt_.max_attempts; ++t) {
      const Point2 p = randomPoint();
      const double yaw = rng_.uniform(-std::numbers::pi, std::numbers::pi);
      if (!inRoom(p, opt_.wall_clearance_m) || !spaced(p, opt_.human_radius_m)) continue;
      if ((p - world_.robot_start).norm() < opt_.robot_entity_clearance_m ||
          (p - world_.robot_goal).norm() < opt_.robot_entity_clearance_m ||
          distanceToSegments(p, lines) < opt_.standing_path_clearance_m) {
        continue;
      }
      addStandingHuman(p, yaw);
      return true;
    }
    return false;
  }

  /// A walking human from `p` (heading to `g`, at rest) with desired speed `speed`.
  void addWalker(const Point2& p, const Point2& g, double speed) {
    SimHuman h;
    h.id = next_id_++;
    h.position = p;
    h.walking = true;
    h.desired_speed = speed;
    h.goal = g;
    h.yaw = std::atan2(g.y() - p.y(), g.x() - p.x());
    world_.humans.push_back(h);
    discs_.push_back({p, opt_.human_radius_m});
  }

  /// The check of robot(): the robot's goal is reachable from its start around walls and objects.
  bool robotGoalReachable() const {
    const adapters::GridGeometry geometry = plannerGeometry(world_.room, kReachResolutionM);
    const adapters::GridF traversal =
        staticTraversal(world_.room, world_.objects, geometry, opt_.robot_planner_inflation_m);
    return reachable(traversal, geometry, world_.robot_start, world_.robot_goal);
  }

 private:
  /// Cells of the reachability grid [m] (the robot planner's resolution, NavOptions).
  static constexpr double kReachResolutionM = 0.1;

  static bool reachable(const adapters::GridF& traversal, const adapters::GridGeometry& geometry,
                        const Point2& s, const Point2& g) {
    return planPath(traversal, geometry, s, g, AStarOptions{0.0, kReachResolutionM}, 0.0)
        .has_value();
  }

  /// Two standing humans facing each other pair_distance_min_m to _max_m apart, interacting.
  bool facingPair() {
    const double hr = opt_.human_radius_m;
    for (int t = 0; t < opt_.max_attempts; ++t) {
      const Point2 p = randomPoint();
      const double yaw = rng_.uniform(-std::numbers::pi, std::numbers::pi);
      const double d = rng_.uniform(opt_.pair_distance_min_m, opt_.pair_distance_max_m);
      const Point2 q = p + d * headingVector(yaw);
      if (!inRoom(p, opt_.wall_clearance_m) || !inRoom(q, opt_.wall_clearance_m)) continue;
      if (!spaced(p, hr) || !spaced(q, hr)) continue;
      const EntityId a = next_id_;
      addStandingHuman(p, yaw);
      addStandingHuman(q, yaw + std::numbers::pi);
      world_.interactions.push_back({a, a + 1});
      return true;
    }
    return false;
  }

  /// A standing human facing an object straight ahead, object_gap_min_m to _max_m between body
  /// and object, the object turned towards the human; interacting.
  bool humanWithObject() {
    const double hr = opt_.human_radius_m;
    for (int t = 0; t < opt_.max_attempts; ++t) {
      const Point2 p = randomPoint();
      const double yaw = rng_.uniform(-std::numbers::pi, std::numbers::pi);
      SimObject o = makeObject(rng_, 0);
      const double d =
          hr + 0.5 * o.length_m + rng_.uniform(opt_.object_gap_min_m, opt_.object_gap_max_m);
      o.position = p + d * headingVector(yaw);
      o.yaw = wrapAngle(yaw + std::numbers::pi);  // the object faces the human
      if (!inRoom(p, opt_.wall_clearance_m) || !footprintInRoom(o.footprint())) continue;
      if (!spaced(p, hr) || !spaced(o.position, o.boundingRadius())) continue;
      const EntityId h = next_id_;
      addStandingHuman(p, yaw);
      world_.interactions.push_back({h, addObject(o)});
      return true;
    }
    return false;
  }

  /// A standing human alone, uniform heading.
  bool loneHuman() {
    for (int t = 0; t < opt_.max_attempts; ++t) {
      const Point2 p = randomPoint();
      const double yaw = rng_.uniform(-std::numbers::pi, std::numbers::pi);
      if (!inRoom(p, opt_.wall_clearance_m) || !spaced(p, opt_.human_radius_m)) continue;
      addStandingHuman(p, yaw);
      return true;
    }
    return false;
  }

  /// One walking human: a start, a goal at least walker_goal_min_distance_m away, a speed.
  bool walkingHuman() {
    const int tries = opt_.max_attempts;
    for (int t = 0; t < tries; ++t) {
      const Point2 p = randomPoint();
      if (!inRoom(p, opt_.walker_wall_clearance_m) || !spaced(p, opt_.human_radius_m)) continue;
      Point2 g;
      bool goal_ok = false;
      for (int s = 0; s < tries && !goal_ok; ++s) {
        g = randomPoint();
        goal_ok = inRoom(g, opt_.walker_wall_clearance_m) &&
                  (g - p).norm() >= opt_.walker_goal_min_distance_m;
      }
      if (!goal_ok) continue;
      SimHuman h;
      h.id = next_id_++;
      h.position = p;
      h.walking = true;
      h.desired_speed = rng_.uniform(opt_.walker_speed_min_mps, opt_.walker_speed_max_mps);
      h.goal = g;
      h.yaw = std::atan2(g.y() - p.y(), g.x() - p.x());
      world_.humans.push_back(h);
      discs_.push_back({p, opt_.human_radius_m});
      return true;
    }
    return false;
  }

  void addStandingHuman(const Point2& p, double yaw) {
    SimHuman h;
    h.id = next_id_++;
    h.position = p;
    h.yaw = wrapAngle(yaw);
    world_.humans.push_back(h);
    discs_.push_back({p, opt_.human_radius_m});
  }

  /// Gives `o` the next id, adds it and returns the id.
  EntityId addObject(SimObject o) {
    o.id = next_id_++;
    discs_.push_back({o.position, o.boundingRadius()});
    world_.objects.push_back(std::move(o));
    return world_.objects.back().id;
  }

  Point2 randomPoint() { return {rng_.uniform(lo_.x(), hi_.x()), rng_.uniform(lo_.y(), hi_.y())}; }

  bool inRoom(const Point2& p, double clearance) const {
    return pointInPolygon(p, world_.room) && distanceToSegments(p, walls_) >= clearance;
  }
  bool spaced(const Point2& p, double radius) const {
    for (const Disc& d : discs_) {
      if ((d.centre - p).norm() < d.radius + radius + opt_.entity_spacing_m) return false;
    }
    return true;
  }
  bool footprintInRoom(const std::vector<Point2>& fp) const {
    for (const Point2& c : fp) {
      if (!pointInPolygon(c, world_.room) || distanceToSegments(c, walls_) < 0.05) return false;
    }
    // A corner of an L room could poke into the footprint even with all corners inside.
    for (const Point2& r : world_.room) {
      if (pointInPolygon(r, fp)) return false;
    }
    return true;
  }
  bool robotClear(const Point2& p) const {
    if (!inRoom(p, opt_.robot_wall_clearance_m)) return false;
    for (const SimHuman& h : world_.humans) {
      if ((h.position - p).norm() < opt_.robot_entity_clearance_m) return false;
    }
    for (const SimObject& o : world_.objects) {
      if (distanceToPolygonArea(p, o.footprint()) < opt_.robot_entity_clearance_m) return false;
    }
    return true;
  }

  Rng& rng_;
  const WorldOptions& opt_;
  World& world_;
  std::vector<Segment> walls_;
  Point2 lo_, hi_;           ///< the room's bounding box
  std::vector<Disc> discs_;  ///< what is placed so far, for spacing
  EntityId next_id_ = 1;
};

/// One attempt at a full layout (steps 1 to 5); false when something did not fit.
bool drawLayout(Rng& rng, const ScenarioSpec& spec, const WorldOptions& opt, World& world) {
  world.humans.clear();
  world.objects.clear();
  world.interactions.clear();
  world.room = drawRoom(rng, opt, world.l_shaped);
  Placement place(rng, opt, world);
  if (!place.standingHumans(spec.standing)) return false;
  place.extraObjects();
  return place.walkingHumans(spec.walking) && place.robot();
}

/// An axis-aligned rectangle `length` along x and `width` along y, counter-clockwise from the
/// origin.
std::vector<Point2> rectangleRoom(double length, double width) {
  return {{0, 0}, {length, 0}, {length, width}, {0, width}};
}

/// One attempt at a walker scenario's layout (docs/navigation.md, "Walker scenarios"); false when
/// the standing people did not fit. The robot always drives along +x. Draws, in order: the
/// lengths of the layout, the lateral offsets, the walker's speed (and for crossing the timing
/// jitter and the side the walker comes from), then the standing people, then the robot's heading.
bool drawWalkerLayout(Rng& rng, const ScenarioSpec& spec, const WorldOptions& opt, World& world) {
  world.humans.clear();
  world.objects.clear();
  world.interactions.clear();
  world.l_shaped = false;
  const double jitter = opt.lateral_jitter_m;
  const double clear = opt.robot_entity_clearance_m;
  auto lateral = [&] { return rng.uniform(-jitter, jitter); };
  Point2 start, goal, walker_start, walker_goal;
  double speed = 0.0;
  switch (spec.layout) {
    case ScenarioLayout::HeadOn:
    case ScenarioLayout::Overtake: {
      const bool headon = spec.layout == ScenarioLayout::HeadOn;
      const double width = headon ? opt.corridor_width_m
                                  : rng.uniform(opt.overtake_width_min_m, opt.overtake_width_max_m);
      const double behind = rng.uniform(opt.corridor_end_min_m, opt.corridor_end_max_m);
      // Overtaking at 0.1 to 0.2 m/s of relative speed needs a longer way: 2 m more.
      const double extra = headon ? 0.0 : 2.0;
      const double path =
          rng.uniform(opt.corridor_path_min_m + extra, opt.corridor_path_max_m + extra);
      const double beyond = rng.uniform(opt.corridor_end_min_m, opt.corridor_end_max_m);
      const double length = behind + path + beyond;
      const double mid = 0.5 * width;
      world.room = rectangleRoom(length, width);
      start = {behind, mid + lateral()};
      goal = {behind + path, mid + lateral()};
      if (headon) {
        // From 1 to 2 m short of the robot's goal (robot_entity_clearance_m from it) to 0 to
        // 0.5 m behind the robot's start: the whole way towards the robot.
        walker_start = {goal.x() - rng.uniform(clear, clear + 1.0), mid + lateral()};
        walker_goal = {start.x() - rng.uniform(0.0, 0.5), mid + lateral()};
        speed = rng.uniform(opt.walker_speed_min_mps, opt.walker_speed_max_mps);
      } else {
        // From 1 to 2 m ahead of the robot to the corridor's far end, the robot's way.
        walker_start = {start.x() + rng.uniform(clear, clear + 1.0), mid + lateral()};
        walker_goal = {length - opt.walker_wall_clearance_m, mid + lateral()};
        speed = rng.uniform(opt.overtake_speed_min_mps, opt.overtake_speed_max_mps);
      }
      break;
    }
    case ScenarioLayout::Crossing: {
      const double path = rng.uniform(opt.crossing_path_min_m, opt.crossing_path_max_m);
      const double f = rng.uniform(0.4, 0.6);       // where along the robot's line the paths cross
      const double margin = rng.uniform(1.0, 1.5);  // room beyond the robot's start and goal [m]
      const double ahead = rng.uniform(2.0, 3.0);   // the walker's goal beyond the crossing [m]
      speed = rng.uniform(opt.walker_speed_min_mps, opt.crossing_speed_max_mps);
      // The robot's nominal time to the crossing point: accelerating to v at a, then cruising,
      // t = d / v + v / (2 a); the walker starts so that it arrives then (give or take the
      // jitter), counting the lag of its own start from rest.
      const double v = opt.robot_nominal_speed_mps;
      const double t_robot = f * path / v + v / (2.0 * opt.robot_nominal_accel_mps2);
      const double t_walker =
          t_robot + rng.uniform(-opt.crossing_timing_jitter_s, opt.crossing_timing_jitter_s);
      const double approach = std::max(speed * (t_walker - opt.walker_start_lag_s), clear);
      const bool from_below = rng.bernoulli(0.5);
      const double edge = opt.walker_wall_clearance_m + 0.2;  // walker line ends from the walls
      const double width = path + 2.0 * margin;
      const double height = edge + approach + ahead + edge;
      world.room = rectangleRoom(width, height);
      const double line_y = from_below ? edge + approach : edge + ahead;
      start = {margin, line_y};
      goal = {margin + path, line_y};
      const double cross_x = margin + f * path;
      const double dir = from_below ? 1.0 : -1.0;  // the walker's direction along y
      walker_start = {cross_x, line_y - dir * approach};
      walker_goal = {cross_x, line_y + dir * ahead};
      break;
    }
    case ScenarioLayout::Room:
      return false;  // not a walker scenario (generateWorld does not call this for it)
  }
  world.robot_start = start;
  world.robot_goal = goal;
  Placement place(rng, opt, world);
  place.addWalker(walker_start, walker_goal, speed);
  const std::vector<Segment> lines = {{start, goal}, {walker_start, walker_goal}};
  for (int k = 0; k < spec.standing; ++k) {
    if (!place.standingOffLines(lines)) return false;
  }
  // Standing people first, then walkers (World::humans); the walker was placed first so that
  // the standing people keep their distance from it.
  std::stable_partition(world.humans.begin(), world.humans.end(),
                        [](const SimHuman& h) { return !h.walking; });
  if (!place.robotGoalReachable()) return false;
  world.robot_start_yaw =
      wrapAngle(std::atan2(goal.y() - start.y(), goal.x() - start.x()) +
                rng.uniform(-opt.robot_yaw_jitter_rad, opt.robot_yaw_jitter_rad));
  return true;
}

}  // namespace

World generateWorld(std::uint64_t seed, const ScenarioSpec& scenario, const WorldOptions& options) {
  options.validate();
  check::that(scenario.standing >= 0, "generateWorld", "scenario.standing", scenario.standing,
              "must be >= 0");
  check::that(scenario.walking >= 0, "generateWorld", "scenario.walking", scenario.walking,
              "must be >= 0");
  Rng rng(streamSeed(seed, 0));
  World world;
  world.seed = seed;
  world.scenario = scenario.name;
  const bool walker_layout = scenario.layout != ScenarioLayout::Room;
  if (walker_layout) {
    check::that(scenario.walking == 1, "generateWorld", "scenario.walking", scenario.walking,
                "must be 1 for a walker scenario (headon, crossing, overtake)");
  }
  for (int attempt = 0; attempt < options.max_attempts * 20; ++attempt) {
    if (walker_layout ? drawWalkerLayout(rng, scenario, options, world)
                      : drawLayout(rng, scenario, options, world)) {
      return world;
    }
  }
  throw std::runtime_error("generateWorld: no layout fits for seed " + std::to_string(seed));
}

Scene sceneInRobotFrame(const std::vector<Point2>& room, const std::vector<SimHuman>& humans,
                        const std::vector<SimObject>& objects,
                        const std::vector<InteractionPair>& interactions, const Point2& robot,
                        double robot_yaw) {
  const double c = std::cos(robot_yaw);
  const double s = std::sin(robot_yaw);
  // p_robot = R(-yaw) (p_world - t)
  auto toRobot = [&](const Point2& p) {
    const Point2 d = p - robot;
    return Point2(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  };
  auto rotate = [&](const Point2& v) {
    return Point2(c * v.x() + s * v.y(), -s * v.x() + c * v.y());
  };
  Scene scene;
  scene.humans.reserve(humans.size());
  for (const SimHuman& h : humans) {
    const Point2 p = toRobot(h.position);
    const Point2 v = rotate(h.velocity);
    scene.humans.push_back({h.id, p.x(), p.y(), wrapAngle(h.yaw - robot_yaw), v.x(), v.y()});
  }
  scene.objects.reserve(objects.size());
  for (const SimObject& o : objects) {
    const Point2 p = toRobot(o.position);
    scene.objects.push_back({o.id, p.x(), p.y(), wrapAngle(o.yaw - robot_yaw)});
  }
  scene.room.reserve(room.size());
  for (const Point2& p : room) scene.room.push_back(toRobot(p));
  for (const InteractionPair& i : interactions) scene.interactions.push_back({i.a, i.b});
  return scene;
}

std::vector<Segment> interactionSegments(const std::vector<SimHuman>& humans,
                                         const std::vector<SimObject>& objects,
                                         const std::vector<InteractionPair>& interactions) {
  auto find = [&](EntityId id, Point2& out) {
    for (const SimHuman& h : humans) {
      if (h.id == id) {
        out = h.position;
        return true;
      }
    }
    for (const SimObject& o : objects) {
      if (o.id == id) {
        out = o.position;
        return true;
      }
    }
    return false;
  };
  std::vector<Segment> segments;
  for (const InteractionPair& i : interactions) {
    Segment s;
    if (find(i.a, s.a) && find(i.b, s.b)) segments.push_back(s);
  }
  return segments;
}

adapters::OccupancyGrid roomOccupancyGrid(const std::vector<Point2>& room, double resolution_m,
                                          double wall_m) {
  if (room.size() < 3 || !(resolution_m > 0) || !(wall_m >= 0)) {
    throw ConfigError(
        "roomOccupancyGrid: needs a polygon of 3 or more points, resolution_m > 0 "
        "and wall_m >= 0");
  }
  double x0 = room[0].x(), y0 = room[0].y(), x1 = x0, y1 = y0;
  for (const auto& p : room) {
    x0 = std::min(x0, p.x());
    y0 = std::min(y0, p.y());
    x1 = std::max(x1, p.x());
    y1 = std::max(y1, p.y());
  }
  const double margin = 1.0;
  adapters::OccupancyGrid g;
  g.frame_id = "map";
  g.resolution = resolution_m;
  g.width = static_cast<std::uint32_t>(std::ceil((x1 - x0 + 2 * margin) / resolution_m));
  g.height = static_cast<std::uint32_t>(std::ceil((y1 - y0 + 2 * margin) / resolution_m));
  g.origin = {x0 - margin, y0 - margin, 0.0};
  const auto walls = polygonEdges(room);
  g.data.assign(static_cast<std::size_t>(g.width) * g.height, -1);
  for (std::uint32_t j = 0; j < g.height; ++j) {
    for (std::uint32_t i = 0; i < g.width; ++i) {
      const Point2 c(g.origin.x + (i + 0.5) * resolution_m, g.origin.y + (j + 0.5) * resolution_m);
      std::int8_t v = -1;
      if (pointInPolygon(c, room)) {
        v = 0;
      } else if (distanceToSegments(c, walls) < wall_m) {
        v = 100;
      }
      g.data[static_cast<std::size_t>(j) * g.width + i] = v;
    }
  }
  return g;
}

}  // namespace sngnn2d::sim
