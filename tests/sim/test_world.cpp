// Worlds and the scenario generator (world.hpp), the robot-frame scene, the robot's limits and
// walls in the simulator.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/sim/simulator.hpp"
#include "sngnn2d/sim/world.hpp"
#include "sngnn2d/validate.hpp"

namespace sim = sngnn2d::sim;
using sngnn2d::Point2;

TEST(World, ScenarioTypes) {
  EXPECT_EQ(sim::scenarioSpec("A").standing, 2);
  EXPECT_EQ(sim::scenarioSpec("A").walking, 1);
  EXPECT_EQ(sim::scenarioSpec("B").standing, 4);
  EXPECT_EQ(sim::scenarioSpec("B").walking, 2);
  EXPECT_EQ(sim::scenarioSpec("C").standing, 5);
  EXPECT_EQ(sim::scenarioSpec("C").walking, 3);
  EXPECT_THROW(sim::scenarioSpec("D"), sngnn2d::ConfigError);
  EXPECT_EQ(sim::scenarioSpec("headon").layout, sim::ScenarioLayout::HeadOn);
  EXPECT_EQ(sim::scenarioSpec("crossing").layout, sim::ScenarioLayout::Crossing);
  EXPECT_EQ(sim::scenarioSpec("overtake").layout, sim::ScenarioLayout::Overtake);
  EXPECT_EQ(sim::scenarioSpec("A").layout, sim::ScenarioLayout::Room);
  for (const std::string& name : sim::scenarioNames()) {
    EXPECT_EQ(sim::scenarioSpec(name).name, name);
  }
  try {
    (void)sim::scenarioSpec("HeadOn");
    FAIL() << "no exception";
  } catch (const sngnn2d::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'HeadOn'"), std::string::npos) << e.what();
  }
}

namespace {

/// The only walking human of a walker scenario's world.
const sim::SimHuman& theWalker(const sim::World& w) {
  const sim::SimHuman* walker = nullptr;
  for (const sim::SimHuman& h : w.humans) {
    if (h.walking) {
      EXPECT_EQ(walker, nullptr) << "more than one walker";
      walker = &h;
    }
  }
  if (walker == nullptr) throw std::runtime_error("no walker");
  return *walker;
}

}  // namespace

TEST(World, WalkerScenariosFollowTheirRules) {
  const sim::WorldOptions opt;
  const double robot_max_speed = sim::RobotLimits{}.max_speed_mps;
  for (const std::string name : {"headon", "crossing", "overtake"}) {
    const sim::ScenarioSpec spec = sim::scenarioSpec(name);
    double min_length = 1e9, max_length = 0.0;
    for (std::uint64_t seed = 1; seed <= 20; ++seed) {
      const sim::World w = sim::generateWorld(seed, spec);
      SCOPED_TRACE(name + " seed " + std::to_string(seed));
      EXPECT_EQ(w.scenario, name);
      EXPECT_GT(sngnn2d::signedArea(w.room), 0.0);
      ASSERT_EQ(w.room.size(), 4u);
      int standing = 0, walking = 0;
      bool walkers_started = false;
      for (const sim::SimHuman& h : w.humans) {
        if (h.walking) walkers_started = true;
        EXPECT_FALSE(!h.walking && walkers_started) << "standing humans come first";
        (h.walking ? walking : standing)++;
        EXPECT_TRUE(sim::pointInPolygon(h.position, w.room));
        EXPECT_GE(sim::distanceToSegments(h.position, w.walls()),
                  (h.walking ? opt.walker_wall_clearance_m : opt.wall_clearance_m) - 1e-9);
        EXPECT_GE((h.position - w.robot_start).norm(), 1.0 - 1e-9);
        EXPECT_GE((h.position - w.robot_goal).norm(), 1.0 - 1e-9);
      }
      EXPECT_EQ(standing, spec.standing);
      EXPECT_EQ(walking, 1);
      EXPECT_TRUE(w.objects.empty());
      // The robot: inside, clear of the walls, heading roughly at its goal.
      EXPECT_GE(sim::distanceToSegments(w.robot_start, w.walls()), 0.6 - 1e-9);
      EXPECT_GE(sim::distanceToSegments(w.robot_goal, w.walls()), 0.6 - 1e-9);
      const Point2 line = w.robot_goal - w.robot_start;
      const Point2 dir = line.normalized();
      EXPECT_GT(sim::headingVector(w.robot_start_yaw).dot(dir), std::cos(0.3) - 1e-9);
      const sim::SimHuman& walker = theWalker(w);
      const Point2 walker_dir = sim::headingVector(walker.yaw);
      EXPECT_NEAR(walker_dir.dot((walker.goal - walker.position).normalized()), 1.0, 1e-9);
      // Standing people off both lines.
      const std::vector<sim::Segment> lines = {{w.robot_start, w.robot_goal},
                                               {walker.position, walker.goal}};
      for (const sim::SimHuman& h : w.humans) {
        if (!h.walking) {
          EXPECT_GE(sim::distanceToSegments(h.position, lines), opt.standing_path_clearance_m);
        }
      }
      const double ahead = (walker.position - w.robot_start).dot(dir);  // along the robot's way
      const double across =
          std::abs((walker.position - w.robot_start).dot(Point2(-dir.y(), dir.x())));
      if (name == "headon") {
        // A 2 m corridor; the walker starts ahead of the robot, on its line, heading at it.
        EXPECT_NEAR(std::min(w.room[2].x(), w.room[2].y()), 2.0, 1e-9);
        EXPECT_GT(ahead, 2.0);
        EXPECT_LT(ahead, line.norm());
        EXPECT_LT(across, 0.5);
        EXPECT_LT(walker_dir.dot(dir), -0.99);
        EXPECT_GE(walker.desired_speed, opt.walker_speed_min_mps);
        EXPECT_LE(walker.desired_speed, opt.walker_speed_max_mps);
      } else if (name == "crossing") {
        // The walker's way is perpendicular to the robot's and crosses it between start and goal,
        // and at their nominal speeds both reach the crossing point within the jitter.
        EXPECT_LT(std::abs(walker_dir.dot(dir)), 0.05);
        EXPECT_GT(ahead, 0.3 * line.norm());
        EXPECT_LT(ahead, 0.7 * line.norm());
        const Point2 normal(-dir.y(), dir.x());
        EXPECT_LT((walker.goal - w.robot_start).dot(normal) *
                      (walker.position - w.robot_start).dot(normal),
                  0.0)
            << "the walker's start and goal lie on both sides of the robot's line";
        const double t_robot = ahead / robot_max_speed + robot_max_speed / (2.0 * 0.5);
        const double t_walker = across / walker.desired_speed + opt.walker_start_lag_s;
        EXPECT_LT(std::abs(t_walker - t_robot), opt.crossing_timing_jitter_s + 1e-9);
      } else {
        // The walker ahead on the robot's line, walking its way, slower than the robot.
        EXPECT_GE(ahead, 1.0 - 1e-9);
        EXPECT_LT(across, 0.5);
        EXPECT_GT(walker_dir.dot(dir), 0.99);
        EXPECT_LT(walker.desired_speed, robot_max_speed);
        EXPECT_GE(walker.desired_speed, opt.overtake_speed_min_mps);
      }
      const double length = line.norm();
      min_length = std::min(min_length, length);
      max_length = std::max(max_length, length);
    }
    EXPECT_GT(max_length - min_length, 0.5) << name << ": lengths vary with the seed";
  }
}

TEST(World, WalkerScenariosAreDeterministicPerSeed) {
  for (const std::string name : {"headon", "crossing", "overtake"}) {
    const sim::World a = sim::generateWorld(9, sim::scenarioSpec(name));
    const sim::World b = sim::generateWorld(9, sim::scenarioSpec(name));
    const sim::World c = sim::generateWorld(10, sim::scenarioSpec(name));
    ASSERT_EQ(a.room.size(), b.room.size());
    for (std::size_t k = 0; k < a.room.size(); ++k) EXPECT_EQ(a.room[k], b.room[k]) << name;
    ASSERT_EQ(a.humans.size(), b.humans.size());
    for (std::size_t k = 0; k < a.humans.size(); ++k) {
      EXPECT_EQ(a.humans[k].position, b.humans[k].position) << name;
      EXPECT_EQ(a.humans[k].goal, b.humans[k].goal) << name;
      EXPECT_EQ(a.humans[k].desired_speed, b.humans[k].desired_speed) << name;
    }
    EXPECT_EQ(a.robot_start, b.robot_start) << name;
    EXPECT_EQ(a.robot_goal, b.robot_goal) << name;
    EXPECT_EQ(a.robot_start_yaw, b.robot_start_yaw) << name;
    EXPECT_NE(a.robot_goal, c.robot_goal) << name;
    sim::Simulator s(a);
    EXPECT_NO_THROW(sngnn2d::validateScene(s.scene())) << name;
  }
}

TEST(World, SameSeedSameWorld) {
  const sim::World a = sim::generateWorld(42, sim::scenarioSpec("C"));
  const sim::World b = sim::generateWorld(42, sim::scenarioSpec("C"));
  ASSERT_EQ(a.room.size(), b.room.size());
  for (std::size_t k = 0; k < a.room.size(); ++k) EXPECT_EQ(a.room[k], b.room[k]);
  ASSERT_EQ(a.humans.size(), b.humans.size());
  for (std::size_t k = 0; k < a.humans.size(); ++k) {
    EXPECT_EQ(a.humans[k].position, b.humans[k].position);
    EXPECT_EQ(a.humans[k].yaw, b.humans[k].yaw);
  }
  EXPECT_EQ(a.robot_start, b.robot_start);
  EXPECT_EQ(a.robot_goal, b.robot_goal);
  const sim::World c = sim::generateWorld(43, sim::scenarioSpec("C"));
  EXPECT_NE(a.robot_start, c.robot_start);
}

TEST(World, GeneratedWorldsFollowTheRules) {
  int l_rooms = 0, rect_rooms = 0, pairs = 0, object_links = 0;
  for (const char* name : {"A", "B", "C"}) {
    const sim::ScenarioSpec spec = sim::scenarioSpec(name);
    for (std::uint64_t seed = 1; seed <= 15; ++seed) {
      const sim::World w = sim::generateWorld(seed, spec);
      SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed));
      EXPECT_GT(sngnn2d::signedArea(w.room), 0.0);  // counter-clockwise
      ASSERT_TRUE(w.room.size() == 4 || w.room.size() == 6);
      (w.room.size() == 6 ? l_rooms : rect_rooms)++;
      Point2 lo = w.room[0], hi = w.room[0];
      for (const Point2& p : w.room) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      EXPECT_GE(hi.x() - lo.x(), 3.0 - 1e-9);
      EXPECT_LE(hi.x() - lo.x(), 10.0 + 1e-9);
      EXPECT_GE(hi.y() - lo.y(), 3.0 - 1e-9);
      EXPECT_LE(hi.y() - lo.y(), 10.0 + 1e-9);
      int standing = 0, walking = 0;
      for (const sim::SimHuman& h : w.humans) {
        (h.walking ? walking : standing)++;
        EXPECT_TRUE(sim::pointInPolygon(h.position, w.room));
        EXPECT_GE(sim::distanceToSegments(h.position, w.walls()), 0.5 - 1e-9);
        if (h.walking) {
          EXPECT_GE(h.desired_speed, 0.5);
          EXPECT_LE(h.desired_speed, 1.2);
        }
      }
      EXPECT_EQ(standing, spec.standing);
      EXPECT_EQ(walking, spec.walking);
      for (const sim::SimObject& o : w.objects) {
        for (const Point2& c : o.footprint()) EXPECT_TRUE(sim::pointInPolygon(c, w.room));
      }
      // Interactions: human-human pairs face each other, humans face their object.
      for (const sim::InteractionPair& i : w.interactions) {
        const sim::SimHuman* a = nullptr;
        for (const auto& h : w.humans) a = h.id == i.a ? &h : a;
        ASSERT_NE(a, nullptr);
        Point2 other = Point2::Zero();
        bool found = false;
        for (const auto& h : w.humans) {
          if (h.id == i.b) {
            other = h.position;
            found = true;
            ++pairs;
          }
        }
        for (const auto& o : w.objects) {
          if (o.id == i.b) {
            other = o.position;
            found = true;
            ++object_links;
          }
        }
        ASSERT_TRUE(found);
        const Point2 d = (other - a->position).normalized();
        EXPECT_NEAR(d.dot(sim::headingVector(a->yaw)), 1.0, 1e-9);
      }
      // The robot: inside, clear of walls and people, start and goal apart.
      EXPECT_GE(sim::distanceToSegments(w.robot_start, w.walls()), 0.6 - 1e-9);
      EXPECT_GE(sim::distanceToSegments(w.robot_goal, w.walls()), 0.6 - 1e-9);
      for (const auto& h : w.humans) {
        EXPECT_GE((h.position - w.robot_start).norm(), 1.0 - 1e-9);
        EXPECT_GE((h.position - w.robot_goal).norm(), 1.0 - 1e-9);
      }
      const double diag = (hi - lo).norm();
      EXPECT_GE((w.robot_goal - w.robot_start).norm(), std::min(3.0, 0.6 * diag) - 1e-9);
    }
  }
  EXPECT_GT(l_rooms, 5);
  EXPECT_GT(rect_rooms, 5);
  EXPECT_GT(pairs, 3);
  EXPECT_GT(object_links, 3);
}

TEST(World, SceneInTheRobotFrame) {
  // The robot at (2, 1) facing +y; a human at (2, 3) facing +y is 2 m straight ahead, facing
  // the same way; a point at (1, 1) is 1 m to its left.
  sim::SimHuman h;
  h.id = 1;
  h.position = {2, 3};
  h.yaw = M_PI / 2;
  h.velocity = {0, 1};
  sim::SimObject o;
  o.id = 2;
  o.position = {1, 1};
  o.yaw = M_PI;
  const std::vector<Point2> room = {{0, 0}, {4, 0}, {4, 4}, {0, 4}};
  const sngnn2d::Scene s = sim::sceneInRobotFrame(room, {h}, {o}, {{1, 2}}, {2, 1}, M_PI / 2);
  ASSERT_EQ(s.humans.size(), 1u);
  EXPECT_NEAR(s.humans[0].x, 2.0, 1e-12);
  EXPECT_NEAR(s.humans[0].y, 0.0, 1e-12);
  EXPECT_NEAR(s.humans[0].yaw, 0.0, 1e-12);
  EXPECT_NEAR(s.humans[0].vx, 1.0, 1e-12);
  EXPECT_NEAR(s.humans[0].vy, 0.0, 1e-12);
  EXPECT_NEAR(s.objects[0].x, 0.0, 1e-12);
  EXPECT_NEAR(s.objects[0].y, 1.0, 1e-12);
  EXPECT_NEAR(s.objects[0].yaw, M_PI / 2, 1e-12);
  EXPECT_NEAR(s.room[0].x(), -1.0, 1e-12);  // world (0, 0): behind-left... 1 m behind, 2 m left
  EXPECT_NEAR(s.room[0].y(), 2.0, 1e-12);
  ASSERT_EQ(s.interactions.size(), 1u);
  EXPECT_NO_THROW(sngnn2d::validateScene(s));
}

TEST(World, GeneratedScenesAreValidForTheEngine) {
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    const sim::World w = sim::generateWorld(seed, sim::scenarioSpec("C"));
    sim::Simulator s(w);
    EXPECT_NO_THROW(sngnn2d::validateScene(s.scene())) << seed;
  }
}

TEST(Simulator, RobotRespectsItsLimitsAndNeverEntersAWall) {
  sim::World w;
  w.room = {{0, 0}, {5, 0}, {5, 3}, {0, 3}};
  w.robot_start = {2.5, 1.5};
  w.robot_start_yaw = 0.0;
  w.robot_goal = {1, 1};
  sim::Simulator s(w);
  const sim::RobotLimits lim;
  double prev_v = 0.0;
  for (int k = 0; k < 400; ++k) {  // full speed at the wall x = 5 for 20 s
    s.step({5.0, 0.0});
    EXPECT_LE(s.robot().v, lim.max_speed_mps + 1e-12);
    EXPECT_LE(s.robot().v - prev_v, lim.max_accel_mps2 * 0.05 + 1e-12);
    prev_v = s.robot().v;
    EXPECT_GE(sim::distanceToSegments(s.robot().position, w.walls()), lim.radius_m - 1e-9);
  }
  EXPECT_EQ(s.collisions().obstacles, 1);  // one contact onset, however long it pushes
  EXPECT_EQ(s.collisions().humans, 0);
  EXPECT_NEAR(s.time(), 20.0, 1e-9);
}

TEST(Simulator, CountsEachContactWithAHumanOnce) {
  sim::World w;
  w.room = {{0, 0}, {8, 0}, {8, 3}, {0, 3}};
  w.robot_start = {1, 1.5};
  w.robot_goal = {7, 1.5};
  sim::SimHuman h;
  h.id = 1;
  h.position = {4, 1.5};
  w.humans.push_back(h);
  sim::Simulator s(w);
  for (int k = 0; k < 500; ++k) s.step({0.5, 0.0});  // straight through the standing human
  EXPECT_EQ(s.collisions().humans, 1);
  EXPECT_GT(s.robot().position.x(), 5.0);  // humans do not block the robot; they are counted
}
