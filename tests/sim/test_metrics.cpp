// The navigation metrics (metrics.hpp) on hand-made trajectories with known answers.
#include <gtest/gtest.h>

#include <cmath>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/sim/metrics.hpp"

namespace sim = sngnn2d::sim;
using sngnn2d::Point2;

namespace {

// The robot along the x axis at x = 0, 1, ..., 10 (t = 2 x), facing +x.
std::vector<sim::TrajectorySample> straightRun() {
  std::vector<sim::TrajectorySample> s;
  for (int k = 0; k <= 10; ++k) s.push_back({2.0 * k, Point2(k, 0), 0.0, {}, {}});
  return s;
}

}  // namespace

TEST(Metrics, StraightRunWithNobodyAround) {
  const sim::EpisodeMetrics m = sim::computeMetrics(straightRun());
  EXPECT_DOUBLE_EQ(m.tau, 20.0);
  EXPECT_DOUBLE_EQ(m.d_t, 10.0);
  EXPECT_DOUBLE_EQ(m.chc, 0.0);
  EXPECT_TRUE(std::isinf(m.d_min));
  EXPECT_EQ(m.si_i, 0.0);
  EXPECT_EQ(m.si_p, 0.0);
  EXPECT_EQ(m.si_r, 0.0);
}

TEST(Metrics, TravelledDistanceOfAnLPath) {
  std::vector<sim::TrajectorySample> s = {{0, {0, 0}, 0, {}, {}},
                                          {1, {3, 0}, 0, {}, {}},
                                          {2, {3, 4}, M_PI / 2, {}, {}},
                                          {3, {0, 0}, M_PI / 2, {}, {}}};
  const sim::EpisodeMetrics m = sim::computeMetrics(s);
  EXPECT_DOUBLE_EQ(m.tau, 3.0);
  EXPECT_DOUBLE_EQ(m.d_t, 3.0 + 4.0 + 5.0);
  EXPECT_DOUBLE_EQ(m.chc, M_PI / 2);
}

TEST(Metrics, CumulativeHeadingChangesWrapAroundPi) {
  std::vector<sim::TrajectorySample> s;
  const double yaws[] = {0.0, 0.5, -0.5, 3.0, -3.0};
  for (int k = 0; k < 5; ++k) s.push_back({double(k), Point2(0, 0), yaws[k], {}, {}});
  // |0.5| + |-1.0| + |wrap(3.5)| + |wrap(-6.0)|: the last two are the short ways round,
  // 2 pi - 3.5 and 2 pi - 6.
  EXPECT_NEAR(sim::computeMetrics(s).chc, 1.5 + (2 * M_PI - 3.5) + (2 * M_PI - 6.0), 1e-12);
}

TEST(Metrics, DistanceAndIntrusionsFromTheCentre) {
  auto s = straightRun();
  for (auto& k : s) k.humans = {Point2(5, 0.4), Point2(20, 20)};
  // Distances to the near human: x = 5 -> 0.4 (intimate), x = 4, 6 -> 1.077 (personal),
  // x = 3, 7 -> 2.04; the other human is always far.
  const sim::EpisodeMetrics m = sim::computeMetrics(s);
  EXPECT_NEAR(m.d_min, 0.4, 1e-12);
  EXPECT_NEAR(m.si_i, 100.0 * 1 / 11, 1e-9);
  EXPECT_NEAR(m.si_p, 100.0 * 3 / 11, 1e-9);
  EXPECT_EQ(m.si_r, 0.0);
}

TEST(Metrics, DistancesFromTheRobotsBody) {
  auto s = straightRun();
  for (auto& k : s) k.humans = {Point2(5, 1.0)};
  sim::MetricsOptions o;
  o.body_offset_m = 0.3;
  // Centre distances 1.0 (x = 5), 1.414 (x = 4, 6), 2.236 (x = 3, 7): minus 0.3 ->
  // 0.7, 1.114, 1.936: three personal intrusions, no intimate one.
  const sim::EpisodeMetrics m = sim::computeMetrics(s, o);
  EXPECT_NEAR(m.d_min, 0.7, 1e-12);
  EXPECT_EQ(m.si_i, 0.0);
  EXPECT_NEAR(m.si_p, 100.0 * 3 / 11, 1e-9);
}

TEST(Metrics, InteractionIntrusions) {
  auto s = straightRun();
  // An interaction segment crossing the path at x = 4 (from (4, -1) to (4, 1)), and one that the
  // robot passes 0.6 m from at x = 8 (from (8, 0.6) to (8, 3)).
  for (auto& k : s)
    k.interactions = {{Point2(4, -1), Point2(4, 1)}, {Point2(8, 0.6), Point2(8, 3)}};
  const sim::EpisodeMetrics m = sim::computeMetrics(s);
  EXPECT_NEAR(m.si_r, 100.0 * 1 / 11, 1e-9);  // only x = 4 is within 0.5 m
  sim::MetricsOptions o;
  o.body_offset_m = 0.3;  // now x = 8 (0.6 - 0.3 = 0.3 m) counts too
  EXPECT_NEAR(sim::computeMetrics(s, o).si_r, 100.0 * 2 / 11, 1e-9);
}

TEST(Metrics, MovingHumans) {
  // A human walking towards the robot's path and away again.
  auto s = straightRun();
  const double ys[] = {5, 4, 3, 2, 1, 0.3, 1, 2, 3, 4, 5};
  for (int k = 0; k <= 10; ++k) s[k].humans = {Point2(k, ys[k])};
  const sim::EpisodeMetrics m = sim::computeMetrics(s);
  EXPECT_NEAR(m.d_min, 0.3, 1e-12);
  EXPECT_NEAR(m.si_i, 100.0 / 11, 1e-9);
  EXPECT_NEAR(m.si_p, 300.0 / 11, 1e-9);  // 1, 0.3, 1
}

TEST(Metrics, EmptyTrajectoryAndBadOptions) {
  const sim::EpisodeMetrics m = sim::computeMetrics({});
  EXPECT_EQ(m.tau, 0.0);
  EXPECT_TRUE(std::isinf(m.d_min));
  sim::MetricsOptions o;
  o.personal_m = -1.0;
  EXPECT_THROW(sim::computeMetrics(straightRun(), o), sngnn2d::ConfigError);
}

TEST(Metrics, TimeToCollisionCasesWithObviousAnswers) {
  constexpr double kR = 0.3 + 0.25;  // robot radius + human radius
  const Point2 zero = Point2::Zero();
  // Head-on at 1 m/s each from 3.55 m apart: 3.55 - 0.55 = 3 m to close at 2 m/s.
  EXPECT_NEAR(sim::timeToCollision({0, 0}, {1, 0}, {3.55, 0}, {-1, 0}, kR), 1.5, 1e-12);
  // Parallel at the same speed: never closer.
  EXPECT_TRUE(std::isinf(sim::timeToCollision({0, 0}, {1, 0}, {0, 1}, {1, 0}, kR)));
  EXPECT_TRUE(std::isinf(sim::timeToCollision({0, 0}, {1, 0}, {3, 0}, {1, 0}, kR)));
  // Moving apart.
  EXPECT_TRUE(std::isinf(sim::timeToCollision({0, 0}, {-1, 0}, {3, 0}, {1, 0}, kR)));
  // Passing by 1 m to the side: never within 0.55 m.
  EXPECT_TRUE(std::isinf(sim::timeToCollision({0, 0}, {1, 0}, {3, 1}, zero, kR)));
  // Already in contact: 0, whatever the velocities.
  EXPECT_EQ(sim::timeToCollision({0, 0}, {-1, 0}, {0.5, 0}, {1, 0}, kR), 0.0);
  // A standing human 2.55 m ahead of the robot at 0.5 m/s: 2 m at 0.5 m/s.
  EXPECT_NEAR(sim::timeToCollision({0, 0}, {0.5, 0}, {2.55, 0}, zero, kR), 4.0, 1e-12);
  // Both still, apart: never.
  EXPECT_TRUE(std::isinf(sim::timeToCollision({0, 0}, zero, {2, 0}, zero, kR)));
}

TEST(Metrics, TtcOverTheEpisode) {
  // The robot at rest at the origin for 11 steps, radii 0.25 + 0.25 (exact in binary); a walker
  // comes at it along x at 1 m/s from 5.5 m away, one step per second, walks through it and on.
  sim::MetricsOptions o;
  o.robot_radius_m = 0.25;
  std::vector<sim::TrajectorySample> s;
  for (int k = 0; k <= 10; ++k) {
    sim::TrajectorySample x;
    x.t = k;
    x.humans = {Point2(5.5 - k, 0)};
    x.human_velocities = {Point2(-1, 0)};
    x.human_walking = {true};
    s.push_back(x);
  }
  // TTC: 5, 4, 3, 2, 1, 0 (0.5 m: contact), 0 (-0.5 m), then moving apart (-1.5 m, ...): inf.
  const sim::EpisodeMetrics m = sim::computeMetrics(s, o);
  EXPECT_EQ(m.ttc_min, 0.0);
  EXPECT_NEAR(m.ttc_lt1, 100.0 * 2 / 11, 1e-9);  // the two contact steps (1.0 is not < 1)
  EXPECT_NEAR(m.ttc_lt2, 100.0 * 3 / 11, 1e-9);  // and TTC = 1
  // Nobody on a collision course: +infinity and 0 %.
  for (auto& x : s) x.human_velocities = {Point2(0, 1)};
  for (int k = 0; k <= 10; ++k) s[k].humans = {Point2(k, 3.0)};
  const sim::EpisodeMetrics far = sim::computeMetrics(s, o);
  EXPECT_TRUE(std::isinf(far.ttc_min));
  EXPECT_EQ(far.ttc_lt1, 0.0);
  EXPECT_EQ(far.ttc_lt2, 0.0);
  // The robot's own velocity counts: driving at a standing human 2.55 m away at 0.5 m/s.
  std::vector<sim::TrajectorySample> d = {{0, {0, 0}, 0, {Point2(2.55, 0)}, {}, {0.5, 0}}};
  EXPECT_NEAR(sim::computeMetrics(d).ttc_min, 4.0, 1e-12);
}

TEST(Metrics, IntrusionsSplitByWalkingAndStanding) {
  auto s = straightRun();
  // A standing human 0.4 m beside x = 5 and a walker 1.0 m beside x = 2 (both fixed here).
  for (auto& k : s) {
    k.humans = {Point2(5, 0.4), Point2(2, 1.0)};
    k.human_walking = {false, true};
  }
  const sim::EpisodeMetrics m = sim::computeMetrics(s);
  // Standing: x = 4, 5, 6 within 1.2 m (1.08, 0.4, 1.08). Walking: x = 2 (1.0) only; x = 1, 3
  // are at 1.41 m.
  EXPECT_NEAR(m.si_p_standing, 100.0 * 3 / 11, 1e-9);
  EXPECT_NEAR(m.si_p_walking, 100.0 * 1 / 11, 1e-9);
  EXPECT_EQ(m.si_i_walking, 0.0);
  EXPECT_NEAR(m.si_i, 100.0 * 1 / 11, 1e-9);  // the standing human at x = 5
  EXPECT_NEAR(m.si_p, 100.0 * 4 / 11, 1e-9);
  // Only standing people: the walking metrics are NaN (no such group), standing defined.
  for (auto& k : s) k.human_walking = {false, false};
  const sim::EpisodeMetrics st = sim::computeMetrics(s);
  EXPECT_TRUE(std::isnan(st.si_i_walking));
  EXPECT_TRUE(std::isnan(st.si_p_walking));
  EXPECT_NEAR(st.si_p_standing, 100.0 * 4 / 11, 1e-9);
  // Nobody at all: every group metric NaN.
  const sim::EpisodeMetrics none = sim::computeMetrics(straightRun());
  EXPECT_TRUE(std::isnan(none.si_p_standing));
  EXPECT_TRUE(std::isnan(none.si_p_walking));
  EXPECT_TRUE(std::isinf(none.ttc_min));
}
