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
