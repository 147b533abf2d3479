// The social force model (social_force.hpp) and the walking humans of the simulator.
#include <gtest/gtest.h>

#include <cmath>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/sim/simulator.hpp"
#include "sngnn2d/sim/social_force.hpp"

namespace sim = sngnn2d::sim;
using sngnn2d::Point2;

namespace {

const std::vector<Point2> kRoom = {{0, 0}, {6, 0}, {6, 4}, {0, 4}};

// Steps one walker alone in kRoom for `seconds`; calls check(walker) after every step.
template <typename Check>
void walkAlone(sim::Walker& w, double seconds, Check check) {
  const sim::SocialForceParams p;
  const auto walls = sim::polygonEdges(kRoom);
  for (int k = 0; k < static_cast<int>(seconds / 0.05); ++k) {
    const Point2 f = sim::socialForce(w, {}, walls, p);
    sim::integrateWalker(w, f, walls, kRoom, p, 0.05);
    check(w);
  }
}

}  // namespace

TEST(SocialForce, ParametersAreHelbingMolnars) {
  const sim::SocialForceParams p;
  EXPECT_EQ(p.tau_s, 0.5);
  EXPECT_EQ(p.v0_m2ps2, 2.1);
  EXPECT_EQ(p.sigma_m, 0.3);
  EXPECT_EQ(p.u0_m2ps2, 10.0);
  EXPECT_EQ(p.r_m, 0.2);
  EXPECT_NEAR(p.fov_half_angle_rad * 2.0 * 180.0 / M_PI, 200.0, 1e-9);
  EXPECT_EQ(p.out_of_view_factor, 0.5);
  EXPECT_NO_THROW(p.validate());
  sim::SocialForceParams bad;
  bad.tau_s = 0.0;
  EXPECT_THROW(bad.validate(), sngnn2d::ConfigError);
}

TEST(SocialForce, GoalAttractionRelaxesToTheDesiredVelocity) {
  sim::Walker w{{1, 2}, {0, 0}, {5, 2}, 1.0};
  const Point2 f = sim::socialForce(w, {}, {}, sim::SocialForceParams{});
  EXPECT_NEAR(f.x(), 1.0 / 0.5, 1e-12);
  EXPECT_NEAR(f.y(), 0.0, 1e-12);
}

TEST(SocialForce, RepulsionPointsAwayAndDecaysWithDistance) {
  const sim::SocialForceParams p;
  sim::Walker w{{0, 0}, {0, 0}, {0, 0}, 1.0};  // at its target: no attraction
  const Point2 near = sim::socialForce(w, {{{0.6, 0}, {0, 0}}}, {}, p);
  const Point2 far = sim::socialForce(w, {{{1.2, 0}, {0, 0}}}, {}, p);
  EXPECT_LT(near.x(), 0.0);
  EXPECT_NEAR(near.y(), 0.0, 1e-12);
  // A standing person: circular potential, |f| = V0 / sigma exp(-d / sigma).
  EXPECT_NEAR(-near.x(), 2.1 / 0.3 * std::exp(-0.6 / 0.3), 1e-9);
  EXPECT_GT(-near.x(), -far.x());
}

TEST(SocialForce, WalkerHeadingIntoAWallNeverCrossesIt) {
  // Its target is straight through the wall at x = 6: the worst case.
  sim::Walker w{{3, 2}, {1.2, 0}, {9, 2}, 1.2};
  double max_x = 0.0;
  walkAlone(w, 30.0, [&](const sim::Walker& s) {
    max_x = std::max(max_x, s.position.x());
    ASSERT_TRUE(sim::pointInPolygon(s.position, kRoom));
  });
  EXPECT_LE(max_x, 6.0 - 0.25 + 1e-9);  // never closer than its body radius
  EXPECT_LT(w.velocity.norm(), 0.05);   // it ends up standing, not pushing through
}

TEST(SocialForce, WalkerFacingAWallTurnsAwayAlongIt) {
  // Walking straight at the wall x = 6 while its target lies beyond it, up and to the right:
  // the wall takes away the x component and the walker turns along the wall.
  sim::Walker w{{4, 1}, {1.0, 0}, {9, 3.5}, 1.0};
  double max_x = 0.0;
  walkAlone(w, 3.0, [&](const sim::Walker& s) { max_x = std::max(max_x, s.position.x()); });
  EXPECT_LE(max_x, 6.0 - 0.25 + 1e-9);
  const double heading = std::atan2(w.velocity.y(), w.velocity.x());
  EXPECT_GT(heading, 60.0 * M_PI / 180.0) << "velocity " << w.velocity.transpose();
  EXPECT_GT(w.velocity.y(), 0.2);
}

TEST(SocialForce, TwoWalkersHeadOnPassEachOther) {
  const sim::SocialForceParams p;
  sim::Walker a{{0, 0}, {1, 0}, {10, 0}, 1.0};
  sim::Walker b{{10, 0.1}, {-1, 0}, {0, 0.1}, 1.0};
  double min_d = 1e9;
  bool passed = false;
  for (int k = 0; k < 400; ++k) {  // 20 s, open space
    const Point2 fa = sim::socialForce(a, {{b.position, b.velocity}}, {}, p);
    const Point2 fb = sim::socialForce(b, {{a.position, a.velocity}}, {}, p);
    sim::integrateWalker(a, fa, {}, {}, p, 0.05);
    sim::integrateWalker(b, fb, {}, {}, p, 0.05);
    min_d = std::min(min_d, (a.position - b.position).norm());
    passed = passed || a.position.x() > b.position.x();
  }
  EXPECT_TRUE(passed);
  EXPECT_GT(min_d, 0.5);  // they never touch (two body radii)
  EXPECT_GT(a.position.x(), 9.0);
  EXPECT_LT(b.position.x(), 1.0);
  EXPECT_LT(std::abs(a.position.y()), 0.5);  // back on their lines
}

TEST(SocialForce, SimulatedWalkersStayInsideAnLShapedRoom) {
  sim::World world;
  world.seed = 11;
  world.scenario = "custom";
  world.room = {{0, 0}, {8, 0}, {8, 3}, {3, 3}, {3, 8}, {0, 8}};  // L
  world.robot_start = {1.5, 1.5};
  world.robot_goal = {1.5, 6.5};
  for (int k = 0; k < 3; ++k) {
    sim::SimHuman h;
    h.id = k + 1;
    h.walking = true;
    h.desired_speed = 1.2;
    h.position = k == 0 ? Point2(7, 1.5) : (k == 1 ? Point2(1.5, 7) : Point2(1.5, 3.5));
    h.goal = k == 0 ? Point2(1.5, 7) : (k == 1 ? Point2(7, 1.5) : Point2(7, 2));
    world.humans.push_back(h);
  }
  sim::Simulator s(world);
  int goals_reached = 0;
  std::vector<Point2> last_goal;
  for (const auto& h : s.humans()) last_goal.push_back(h.goal);
  for (int k = 0; k < 1200; ++k) {  // 60 s, the robot standing still
    s.step({});
    for (std::size_t h = 0; h < s.humans().size(); ++h) {
      const Point2 p = s.humans()[h].position;
      ASSERT_TRUE(sim::pointInPolygon(p, world.room)) << "t " << s.time() << " human " << h;
      ASSERT_GE(sim::distanceToSegments(p, world.walls()), 0.25 - 1e-9);
      if (s.humans()[h].goal != last_goal[h]) {
        ++goals_reached;
        last_goal[h] = s.humans()[h].goal;
      }
    }
  }
  EXPECT_GE(goals_reached, 3);  // they go round the inner corner and on to new goals
}
