// The rollout baseline (EngineOptions::rollout, docs/dynamics.md): the static model run on each
// constant-velocity prediction of the scene, combined with the teacher's rule (motion.hpp).
// The map checks use the shipped static model and skip with a message when it is absent.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cost_probe.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/motion.hpp"
#include "sngnn2d/socnav1.hpp"

namespace sngnn2d {
namespace {

using test::meanCost;
using test::room;

const std::filesystem::path kModel =
    std::filesystem::path(SNGNN2D_SOURCE_DIR) / "models" / "sngnn2d.model";

// A walker 2 m ahead on the left crossing towards the right at 1 m/s, and a standing pair.
Scene walkerScene() {
  Scene s = room();
  s.humans = {{1, 2.0, 1.5, -M_PI / 2, 0.0, -1.0}, {2, -1.5, -2.0, 0.0}, {3, -0.5, -2.0, M_PI}};
  s.interactions = {{2, 3}};
  return s;
}

EngineOptions rolloutOptions() {
  EngineOptions o;
  o.rollout = PredictionOptions{};
  return o;
}

TEST(Rollout, PredictScenesIsPredictSceneAtEveryTime) {
  Scene s = walkerScene();
  s.humans.push_back({4, 3.0, 0.0, 0.0, 2.0, 0.0});  // walks into the wall at x = 4 and stops
  s.humans[1].vx = 0.5;                              // the pair walks together
  const PredictionOptions motion;
  std::vector<Scene> all;
  predictScenes(s, motion, all);
  ASSERT_EQ(all.size(), motion.times_s.size());
  for (std::size_t k = 0; k < all.size(); ++k) {
    EXPECT_EQ(toSocNav1(all[k]), toSocNav1(predictScene(s, motion.times_s[k], motion))) << k;
  }
  EXPECT_EQ(firstWithSameHumans(all, 0), 0u);
  EXPECT_EQ(firstWithSameHumans(all, 1), 1u);  // everybody but the stopped walker moves on
}

TEST(Rollout, RefusesUnusableOptionsAndVelocityAwareModels) {
  EngineOptions bad = rolloutOptions();
  bad.rollout->tau_s = 0.0;
  try {
    Engine e(initRandomModel({}, 1), bad);
    FAIL() << "tau_s = 0 accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("rollout"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tau_s"), std::string::npos) << e.what();
  }
  ArchitectureOptions arch;
  arch.schema = GraphSchema::Dynamic;
  try {
    Engine e(initRandomModel(arch, 2), rolloutOptions());
    FAIL() << "a dynamic-schema model accepted for the rollout";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("schema"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(Engine(initRandomModel({}, 3), rolloutOptions()));
}

TEST(Rollout, IsTheCombinationOfThePlainMapsOfThePredictedScenes) {
  // Untrained weights are enough for the arithmetic: the rollout is exactly the rule applied to
  // the plain engine's maps of predictScene's scenes.
  const Engine plain(initRandomModel({}, 4));
  const Engine rollout(initRandomModel({}, 4), rolloutOptions());
  const Scene s = walkerScene();
  const PredictionOptions motion;
  std::vector<MapF> maps;
  for (double t : motion.times_s) maps.push_back(plain.infer(predictScene(s, t, motion)));
  MapF expected;
  combinePredictedMaps(maps, motion, expected);
  InferTiming timing;
  MapF got;
  rollout.infer(s, got, &timing);
  EXPECT_EQ(timing.passes, 5);
  EXPECT_EQ((got - expected).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(Rollout, OnePassAndThePlainMapWhenNobodyMoves) {
  const Engine plain(initRandomModel({}, 6));
  const Engine rollout(initRandomModel({}, 6), rolloutOptions());
  Scene s = walkerScene();
  s.humans[0].vx = s.humans[0].vy = 0.0;
  InferTiming timing;
  MapF got;
  rollout.infer(s, got, &timing);
  EXPECT_EQ(timing.passes, 1);
  EXPECT_EQ((got - plain.infer(s)).cwiseAbs().maxCoeff(), 0.0f);
}

TEST(Rollout, BadScenesAreRejectedAndTheNextIsServed) {
  const Engine rollout(initRandomModel({}, 7), rolloutOptions());
  Scene bad = walkerScene();
  bad.humans[0].vx = std::nan("");
  MapF out;
  EXPECT_THROW(rollout.infer(bad, out), InvalidSceneError);
  EXPECT_NO_THROW(rollout.infer(walkerScene(), out));
}

TEST(Rollout, TheShippedModelAddsCostWhereTheWalkerGoes) {
  if (!std::filesystem::exists(kModel)) GTEST_SKIP() << "no trained model at " << kModel;
  const Engine plain(loadModel(kModel));
  const Engine rollout(loadModel(kModel), rolloutOptions());
  const Scene s = walkerScene();  // at (2, 1.5), walking to -y: reaches (2, -0.5) in 2 s
  const MapF a = plain.infer(s), b = rollout.infer(s);
  // The rollout never lowers cost (its t = 0 term is the plain map).
  EXPECT_LE((b - a).maxCoeff(), 0.0f);
  const double ahead = meanCost(b, 2.0, 0.0, 0.4) - meanCost(a, 2.0, 0.0, 0.4);
  const double behind = meanCost(b, 2.0, 3.0, 0.4) - meanCost(a, 2.0, 3.0, 0.4);
  EXPECT_GT(ahead, 0.05) << "ahead of the walker " << ahead;
  EXPECT_LT(behind, 0.01) << "behind the walker " << behind;
}

}  // namespace
}  // namespace sngnn2d
