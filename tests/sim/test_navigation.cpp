// The control loop (navigation.hpp): every method reaches the goal of an empty room by a
// near-straight path, episodes are deterministic, batches do not depend on the thread count.
#include <gtest/gtest.h>

#include <cmath>

#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/model.hpp"
#include "sngnn2d/sim/navigation.hpp"

namespace sim = sngnn2d::sim;
using sngnn2d::Point2;

namespace {

sim::World emptyRoom() {
  sim::World w;
  w.seed = 5;
  w.scenario = "custom";
  w.room = {{0, 0}, {8, 0}, {8, 5}, {0, 5}};
  w.robot_start = {1.0, 2.5};
  w.robot_start_yaw = 0.0;
  w.robot_goal = {7.0, 2.5};
  return w;
}

std::shared_ptr<const sngnn2d::Engine> randomEngine() {
  // An untrained model made here (never a file in the repository).
  return std::make_shared<const sngnn2d::Engine>(
      sngnn2d::initRandomModel(sngnn2d::ArchitectureOptions{}, 2024));
}

void expectNearStraight(const sim::EpisodeResult& r, const sim::World& w) {
  SCOPED_TRACE(r.method);
  EXPECT_TRUE(r.reached);
  EXPECT_TRUE(r.success);
  EXPECT_EQ(r.collisions.total(), 0);
  EXPECT_EQ(r.plan_failures, 0);
  const double straight = (w.robot_goal - w.robot_start).norm() - 0.3;  // stops within 0.3 m
  EXPECT_LT(r.metrics.d_t, 1.05 * straight + 0.1);
  EXPECT_LT(r.metrics.chc, 0.5);
  // 5.7 m at 0.5 m/s is 11.4 s; acceleration and the final slow-down add a little.
  EXPECT_LT(r.metrics.tau, 16.0);
  double worst_offset = 0.0;
  for (const Point2& p : r.robot_path) worst_offset = std::max(worst_offset, std::abs(p.y() - 2.5));
  EXPECT_LT(worst_offset, 0.3);
  EXPECT_TRUE(std::isinf(r.metrics.d_min));
}

}  // namespace

TEST(Navigation, EmptyRoomNearStraightWithEveryMethod) {
  const sim::World w = emptyRoom();
  expectNearStraight(sim::runEpisode(w, *sim::makePlainMethod()), w);
  expectNearStraight(sim::runEpisode(w, *sim::makeGmmMethod()), w);
  expectNearStraight(sim::runEpisode(w, *sim::makeSngnn2dMethod(randomEngine())), w);
}

TEST(Navigation, GoalBehindTheRobotStillStraightAfterTurning) {
  sim::World w = emptyRoom();
  w.robot_start_yaw = M_PI;  // facing away from the goal
  const sim::EpisodeResult r = sim::runEpisode(w, *sim::makePlainMethod());
  EXPECT_TRUE(r.success);
  EXPECT_NEAR(r.metrics.chc, M_PI, 0.6);  // one half turn, then straight
  EXPECT_LT(r.metrics.d_t, 6.5);
}

TEST(Navigation, GmmGoesAroundAStandingPersonPlainGoesThrough) {
  sim::World w = emptyRoom();
  sim::SimHuman h;
  h.id = 1;
  h.position = {4.0, 2.5};
  h.yaw = M_PI / 2;
  w.humans.push_back(h);
  const sim::EpisodeResult plain = sim::runEpisode(w, *sim::makePlainMethod());
  const sim::EpisodeResult gmm = sim::runEpisode(w, *sim::makeGmmMethod());
  EXPECT_GE(plain.collisions.humans, 1);
  EXPECT_EQ(gmm.collisions.total(), 0);
  EXPECT_TRUE(gmm.success);
  EXPECT_GT(gmm.metrics.d_min, plain.metrics.d_min + 0.3);
  EXPECT_LT(gmm.metrics.si_i, plain.metrics.si_i);
}

TEST(Navigation, EpisodesAreDeterministic) {
  const sim::World w = sim::generateWorld(3, sim::scenarioSpec("C"));
  const auto gmm = sim::makeGmmMethod();
  const sim::EpisodeResult a = sim::runEpisode(w, *gmm);
  const sim::EpisodeResult b = sim::runEpisode(w, *gmm);
  EXPECT_EQ(a.metrics.tau, b.metrics.tau);
  EXPECT_EQ(a.metrics.d_t, b.metrics.d_t);
  EXPECT_EQ(a.metrics.chc, b.metrics.chc);
  EXPECT_EQ(a.metrics.si_p, b.metrics.si_p);
  EXPECT_EQ(a.robot_path.size(), b.robot_path.size());
}

TEST(Navigation, BatchIsTheSameWithOneOrTwoThreads) {
  sim::BatchSpec spec;
  spec.scenario = "B";
  spec.episodes = 4;
  spec.seed = 100;
  sim::NavOptions o;
  o.keep_trajectory = false;
  o.timeout_s = 30.0;
  const auto gmm = sim::makeGmmMethod();
  const auto one = sim::runBatch(spec, *gmm, o);
  spec.jobs = 2;
  const auto two = sim::runBatch(spec, *gmm, o);
  ASSERT_EQ(one.size(), 4u);
  for (std::size_t k = 0; k < one.size(); ++k) {
    EXPECT_EQ(one[k].seed, 100 + k);
    EXPECT_EQ(one[k].seed, two[k].seed);
    EXPECT_EQ(one[k].metrics.d_t, two[k].metrics.d_t);
    EXPECT_EQ(one[k].metrics.si_r, two[k].metrics.si_r);
    EXPECT_EQ(one[k].reached, two[k].reached);
  }
}

TEST(Navigation, RejectsBadOptions) {
  sim::NavOptions o;
  o.control_rate_hz = 50.0;  // faster than the 20 Hz simulation
  EXPECT_THROW(sim::runEpisode(emptyRoom(), *sim::makePlainMethod(), o), sngnn2d::ConfigError);
  o = {};
  o.sim.dt_s = 0.1;
  EXPECT_THROW(sim::runEpisode(emptyRoom(), *sim::makePlainMethod(), o), sngnn2d::ConfigError);
  sngnn2d::ArchitectureOptions one_d;
  one_d.kind = sngnn2d::ModelKind::Score1D;
  auto engine = std::make_shared<const sngnn2d::Engine>(sngnn2d::initRandomModel(one_d, 1));
  EXPECT_THROW(sim::makeSngnn2dMethod(engine), sngnn2d::ConfigError);
}

TEST(Navigation, WalkerScenariosRunWithPlainAndGmmVel) {
  // One episode of each walker scenario (seed 1, as runBatch runs it) with plain and gmm-vel: the
  // walker and the standing people make every group metric defined, and the TTC is consistent.
  sim::BatchSpec spec;
  spec.episodes = 1;
  spec.seed = 1;
  sim::NavOptions o;
  o.keep_trajectory = false;
  o.timeout_s = 40.0;
  for (const std::string scenario : {"headon", "crossing", "overtake"}) {
    spec.scenario = scenario;
    for (const std::string method : {"plain", "gmm-vel"}) {
      SCOPED_TRACE(scenario + " " + method);
      const auto results = sim::runBatch(spec, *sim::makeMethod(method), o);
      ASSERT_EQ(results.size(), 1u);
      const sim::EpisodeResult& r = results[0];
      EXPECT_EQ(r.scenario, scenario);
      EXPECT_EQ(r.method, method);
      EXPECT_EQ(r.collisions.obstacles, 0);
      EXPECT_GT(r.plans, 0);
      EXPECT_TRUE(std::isfinite(r.metrics.si_i_walking));
      EXPECT_TRUE(std::isfinite(r.metrics.si_p_walking));
      EXPECT_TRUE(std::isfinite(r.metrics.si_p_standing));
      EXPECT_LE(r.metrics.si_p_walking, r.metrics.si_p + 1e-9);
      EXPECT_LE(r.metrics.si_p_standing, r.metrics.si_p + 1e-9);
      EXPECT_LE(r.metrics.ttc_lt1, r.metrics.ttc_lt2);
      EXPECT_GE(r.metrics.ttc_min, 0.0);
      if (r.collisions.humans > 0) {
        EXPECT_EQ(r.metrics.ttc_min, 0.0);
      }
    }
  }
}

TEST(Navigation, HeadOnWalkerBringsTheRobotOnACollisionCourse) {
  // Head-on in a 2 m corridor: at some step the walker and the plain robot close in on each other.
  const sim::World w = sim::generateWorld(2, sim::scenarioSpec("headon"));
  sim::NavOptions o;
  o.keep_trajectory = false;
  o.timeout_s = 30.0;
  const sim::EpisodeResult r = sim::runEpisode(w, *sim::makePlainMethod(), o);
  EXPECT_TRUE(std::isfinite(r.metrics.ttc_min));
  EXPECT_GT(r.metrics.ttc_lt2, 0.0);
  EXPECT_GT(r.metrics.si_p_walking, 0.0);
}

TEST(Navigation, LearnedMethodsTakeTheModelOfTheirKind) {
  const auto static_engine = randomEngine();
  sngnn2d::ArchitectureOptions arch;
  arch.schema = sngnn2d::GraphSchema::Dynamic;
  const auto dynamic_engine =
      std::make_shared<const sngnn2d::Engine>(sngnn2d::initRandomModel(arch, 2025));
  EXPECT_EQ(sim::makeMethod("sngnn2d", static_engine)->name(), "sngnn2d");
  EXPECT_EQ(sim::makeMethod("sngnn2d", dynamic_engine)->name(), "sngnn2d");  // any 2d model
  EXPECT_EQ(sim::makeMethod("sngnn2d-rollout", static_engine)->name(), "sngnn2d-rollout");
  EXPECT_EQ(sim::makeMethod("sngnn2d-dynamic", nullptr, dynamic_engine)->name(), "sngnn2d-dynamic");
  const auto refused = [](auto&& make, const std::string& what) {
    try {
      make();
      ADD_FAILURE() << "accepted: " << what;
    } catch (const sngnn2d::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  refused([&] { sim::makeMethod("sngnn2d-rollout", dynamic_engine); }, "schema");
  refused([&] { sim::makeMethod("sngnn2d-dynamic", nullptr, static_engine); }, "schema");
  refused([&] { sim::makeMethod("sngnn2d-dynamic", static_engine); }, "velocity-aware");
  refused([&] { sim::makeMethod("sngnn2d-rollout"); }, "needs an engine");
}

TEST(Navigation, RolloutMethodIsTheEnginesRollout) {
  // The method's map of a scene with a walker is 1 - the rollout engine's map of that scene.
  const auto engine = randomEngine();
  sngnn2d::Scene s;
  s.room = {{-3, -3}, {4, -3}, {4, 3}, {-3, 3}};
  s.humans = {{1, 2.0, 1.0, -M_PI / 2, 0.0, -1.0}};
  sngnn2d::EngineOptions o;
  o.rollout = sngnn2d::PredictionOptions{};
  const sngnn2d::Engine rollout(engine->model(), o);
  sngnn2d::MapF cost;
  ASSERT_TRUE(sim::makeMethod("sngnn2d-rollout", engine)->socialCost(s, cost));
  const sngnn2d::MapF expected = (1.0F - rollout.infer(s).array()).matrix();
  EXPECT_EQ((cost - expected).cwiseAbs().maxCoeff(), 0.0F);
  sngnn2d::MapF plain;
  sim::makeMethod("sngnn2d", engine)->socialCost(s, plain);
  EXPECT_GT((cost - plain).cwiseAbs().maxCoeff(), 1e-4F) << "the walker's future is missing";
}

TEST(Navigation, CostMappingLinearIsTodaysAndPowerOneIsTheSame) {
  // The default (linear) skips the mapping; power:1 goes through it and must give the same
  // episode bit for bit (c^1 = c); a stronger mapping changes the path.
  const sim::World w = sim::generateWorld(3, sim::scenarioSpec("C"));
  const auto gmm = sim::makeGmmMethod();
  sim::NavOptions o;
  o.keep_trajectory = false;
  const sim::EpisodeResult base = sim::runEpisode(w, *gmm, o);
  o.cost_mapping = sim::StepCostMapping::parse("linear");
  const sim::EpisodeResult linear = sim::runEpisode(w, *gmm, o);
  o.cost_mapping = sim::StepCostMapping::parse("power:1");
  const sim::EpisodeResult power1 = sim::runEpisode(w, *gmm, o);
  for (const sim::EpisodeResult* r : {&linear, &power1}) {
    EXPECT_EQ(r->metrics.tau, base.metrics.tau);
    EXPECT_EQ(r->metrics.d_t, base.metrics.d_t);
    EXPECT_EQ(r->metrics.chc, base.metrics.chc);
    EXPECT_EQ(r->metrics.si_p, base.metrics.si_p);
  }
  o.cost_mapping = sim::StepCostMapping::parse("floor:0.9");
  const sim::EpisodeResult floor = sim::runEpisode(w, *gmm, o);
  EXPECT_NE(floor.metrics.d_t, base.metrics.d_t);
  o.cost_mapping.kind = sim::StepCostMapping::Kind::Power;
  o.cost_mapping.parameter = -2.0;
  EXPECT_THROW(sim::runEpisode(w, *gmm, o), sngnn2d::ConfigError);
}

TEST(Navigation, FloorZeroesCostsBelowItInThePlanner) {
  // A person beside the straight line: gmm's cost on the line is low (< 0.5); floor:0.5 removes
  // it, so the robot drives as plain does; linear keeps it and the robot bends away.
  sim::World w = emptyRoom();
  sim::SimHuman h;
  h.id = 1;
  h.position = {4.0, 1.4};
  h.yaw = M_PI / 2;
  w.humans.push_back(h);
  sim::NavOptions o;
  const auto gmm = sim::makeGmmMethod();
  const sim::EpisodeResult linear = sim::runEpisode(w, *gmm, o);
  o.cost_mapping = sim::StepCostMapping::parse("floor:0.99");
  const sim::EpisodeResult floored = sim::runEpisode(w, *gmm, o);
  const sim::EpisodeResult plain = sim::runEpisode(w, *sim::makePlainMethod(), sim::NavOptions{});
  EXPECT_GT(linear.metrics.d_min, plain.metrics.d_min + 0.05);
  EXPECT_NEAR(floored.metrics.d_t, plain.metrics.d_t, 0.05);
}
