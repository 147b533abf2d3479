// The Gaussian proxemics baseline (gmm.hpp): shape, orientation, cell order, interactions.
#include <gtest/gtest.h>

#include <cmath>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/sim/gmm.hpp"

namespace sim = sngnn2d::sim;
using sngnn2d::Scene;

namespace {

Scene oneHuman(double x, double y, double yaw) {
  Scene s;
  s.humans.push_back({1, x, y, yaw, 0, 0});
  return s;
}

}  // namespace

TEST(Gmm, AsymmetricPersonalSpace) {
  const sim::GmmParams p;
  const Scene s = oneHuman(0, 0, 0);  // facing +x
  EXPECT_NEAR(sim::gmmCostAt(s, p, 0, 0), 1.0, 1e-12);
  EXPECT_NEAR(sim::gmmCostAt(s, p, 1.0, 0), std::exp(-1.0 / (2 * 1.0 * 1.0)), 1e-12);   // front
  EXPECT_NEAR(sim::gmmCostAt(s, p, -1.0, 0), std::exp(-1.0 / (2 * 0.5 * 0.5)), 1e-12);  // rear
  const double side = std::exp(-1.0 / (2 * (2.0 / 3) * (2.0 / 3)));
  EXPECT_NEAR(sim::gmmCostAt(s, p, 0, 1.0), side, 1e-12);
  EXPECT_NEAR(sim::gmmCostAt(s, p, 0, -1.0), side, 1e-12);
  EXPECT_GT(sim::gmmCostAt(s, p, 1.5, 0), sim::gmmCostAt(s, p, -1.5, 0));
  EXPECT_NEAR(sim::gmmCostAt(s, p, 1.18, 0), 0.5, 0.01);  // Hall's personal distance ahead
}

TEST(Gmm, FollowsTheHeading) {
  const sim::GmmParams p;
  const Scene s = oneHuman(1, 1, M_PI / 2);                        // facing +y (the robot's left)
  EXPECT_NEAR(sim::gmmCostAt(s, p, 1, 2), std::exp(-0.5), 1e-12);  // in front
  EXPECT_NEAR(sim::gmmCostAt(s, p, 1, 0), std::exp(-2.0), 1e-12);  // behind
}

TEST(Gmm, MapUsesTheEngineCellOrder) {
  // A human 2 m ahead and 1 m to the left is the engine's cell (18, 27) (docs/conventions.md).
  const sngnn2d::MapF m = sim::gmmCostMap(oneHuman(2.0, 1.0, 0.3));
  ASSERT_EQ(m.rows(), sngnn2d::kMapSize);
  Eigen::Index r, c;
  m.maxCoeff(&r, &c);
  EXPECT_EQ(r, 18);
  EXPECT_EQ(c, 27);
  EXPECT_NEAR(m(18, 27), 1.0, 1e-6);
  EXPECT_GE(m.minCoeff(), 0.0F);
  EXPECT_LE(m.maxCoeff(), 1.0F);
}

TEST(Gmm, NobodyMeansNoCost) {
  EXPECT_EQ(sim::gmmCostMap(Scene{}).maxCoeff(), 0.0F);
}

TEST(Gmm, InteractionSpaceBetweenTwoHumans) {
  // Two people 4 m apart facing away from each other, interacting: the interaction Gaussian
  // is what covers the space between them.
  Scene s;
  s.humans.push_back({1, 0, -2, -M_PI / 2, 0, 0});
  s.humans.push_back({2, 0, 2, M_PI / 2, 0, 0});
  const sim::GmmParams p;
  const double without = sim::gmmCostAt(s, p, 0, 0);
  EXPECT_NEAR(without, std::exp(-4.0 / (2 * 0.25)), 1e-12);  // their rear Gaussians only
  s.interactions.push_back({1, 2});
  EXPECT_NEAR(sim::gmmCostAt(s, p, 0, 0), 1.0, 1e-12);
  // Across the segment: sigma_across = 0.5 m.
  EXPECT_NEAR(sim::gmmCostAt(s, p, 0.5, 0), std::exp(-0.5), 1e-9);
  // Along it: s_along = 0.5 * 4 m.
  EXPECT_NEAR(sim::gmmCostAt(s, p, 0, 1.0), std::exp(-1.0 / 8.0), 1e-9);
}

TEST(Gmm, HumanObjectInteraction) {
  Scene s;
  s.humans.push_back({1, 0, 0, 0, 0, 0});
  s.objects.push_back({2, 1.0, 0, M_PI});
  s.interactions.push_back({1, 2});
  s.interactions.push_back({1, 99});  // unknown id: ignored
  const sim::GmmParams p;
  // Midpoint (0.5, 0): max(personal front exp(-0.25 / 2), interaction 1).
  EXPECT_NEAR(sim::gmmCostAt(s, p, 0.5, 0), 1.0, 1e-12);
  // Beyond the object at (1.6, 0.5): the interaction (s_along = max(0.5, 0.3)) has decayed.
  const double inter = std::exp(-(1.1 * 1.1) / (2 * 0.25) - 0.25 / (2 * 0.25));
  const double personal = std::exp(-(1.6 * 1.6) / 2.0 - 0.25 / (2 * 4.0 / 9.0));
  EXPECT_NEAR(sim::gmmCostAt(s, p, 1.6, 0.5), std::max(inter, personal), 1e-9);
}

TEST(Gmm, RejectsBadParameters) {
  sim::GmmParams p;
  p.sigma_side_m = 0.0;
  EXPECT_THROW(sim::gmmCostMap(Scene{}, p), sngnn2d::ConfigError);
}

namespace {

Scene oneWalker(double vx, double vy) {
  Scene s;
  s.humans.push_back({1, 0, 0, std::atan2(vy, vx), vx, vy});  // at the robot, facing its motion
  return s;
}

}  // namespace

TEST(GmmVel, StretchedInFrontOfAWalkerNotBehind) {
  const sim::GmmParams gmm;
  const sim::GmmVelParams vel;
  const Scene s = oneWalker(1.0, 0.0);  // 1 m/s along +x
  // 1.5 m ahead: gmm's exp(-1.5^2 / 2) against the stretched front variance 1 + 5 * 1 = 6 times.
  EXPECT_GT(sim::gmmVelCostAt(s, vel, 1.5, 0), sim::gmmCostAt(s, gmm, 1.5, 0) + 0.2);
  EXPECT_NEAR(sim::gmmVelCostAt(s, vel, 1.5, 0), std::exp(-1.5 * 1.5 / (2 * 6.0)), 1e-12);
  // Behind and beside: unchanged.
  EXPECT_NEAR(sim::gmmVelCostAt(s, vel, -1.0, 0), sim::gmmCostAt(s, gmm, -1.0, 0), 1e-12);
  EXPECT_NEAR(sim::gmmVelCostAt(s, vel, 0, 1.0), sim::gmmCostAt(s, gmm, 0, 1.0), 1e-12);
  // Faster walkers stretch more; the peak stays at gmm's amplitude 1 (never above).
  const Scene slow = oneWalker(0.5, 0.0);
  EXPECT_GT(sim::gmmVelCostAt(s, vel, 1.5, 0), sim::gmmVelCostAt(slow, vel, 1.5, 0));
  EXPECT_NEAR(sim::gmmVelCostAt(s, vel, 0, 0), 1.0, 1e-12);
  const sngnn2d::MapF m = sim::gmmVelCostMap(s);
  EXPECT_LE(m.maxCoeff(), 1.0F);
  EXPECT_GE(m.minCoeff(), 0.0F);
}

TEST(GmmVel, FollowsTheVelocityNotTheHeading) {
  // Facing +x but walking along +y (the robot's left): the stretch is along +y.
  Scene s;
  s.humans.push_back({1, 0, 0, 0.0, 0.0, 1.0});
  const sim::GmmVelParams vel;
  EXPECT_NEAR(sim::gmmVelCostAt(s, vel, 0, 1.5), std::exp(-1.5 * 1.5 / (2 * 6.0)), 1e-12);
  EXPECT_LT(sim::gmmVelCostAt(s, vel, 0, -1.0), sim::gmmVelCostAt(s, vel, 0, 1.0));
  // Below 0.1 m/s (the ROS plugin's "still") the velocity is ignored.
  Scene still;
  still.humans.push_back({1, 0, 0, 0.0, 0.0, 0.05});
  EXPECT_EQ(sim::gmmVelCostAt(still, vel, 0, 1.5), sim::gmmCostAt(still, sim::GmmParams{}, 0, 1.5));
}

TEST(GmmVel, AllSpeedsZeroIsGmm) {
  // Two standing people, an interaction and a person facing an object: gmm's map within 1e-6.
  Scene s;
  s.humans.push_back({1, 2.0, 1.0, 0.3, 0, 0});
  s.humans.push_back({2, 3.0, 1.5, -2.8, 0, 0});
  s.humans.push_back({3, -1.0, -2.0, 1.2, 0, 0});
  s.objects.push_back({4, -1.0, -1.2, 0.0});
  s.interactions.push_back({1, 2});
  s.interactions.push_back({3, 4});
  const sngnn2d::MapF a = sim::gmmCostMap(s);
  const sngnn2d::MapF b = sim::gmmVelCostMap(s);
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-6F);
  EXPECT_GT(a.maxCoeff(), 0.9F);
}

TEST(GmmVel, BadParameters) {
  sim::GmmVelParams p;
  p.speed_factor = -1.0;
  EXPECT_THROW(sim::gmmVelCostMap(oneWalker(1, 0), p), sngnn2d::ConfigError);
  p = {};
  p.amplitude = 1.5;  // above the planner's largest social cost
  EXPECT_THROW(sim::gmmVelCostMap(oneWalker(1, 0), p), sngnn2d::ConfigError);
  p = {};
  p.gmm.sigma_front_m = 0.0;
  EXPECT_THROW(sim::gmmVelCostMap(oneWalker(1, 0), p), sngnn2d::ConfigError);
}
