#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <thread>

#include "allocation_counter.hpp"  // replaces operator new: this file only
#include "matrix_compare.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d {
namespace {

Scene exampleScene() {
  Scene s;
  s.humans = {{1, 1.5, 1.0, -M_PI / 2}, {2, 1.5, -0.5, M_PI / 2}, {3, -2.0, 2.5, 0.0}};
  s.objects = {{4, 2.5, -2.0, M_PI}};
  s.interactions = {{1, 2}, {3, 4}};
  s.room = {{-3.5, -3.2}, {3.4, -3.2}, {3.4, 3.6}, {-3.5, 3.6}};
  return s;
}

const Engine& engine2d() {
  static const Engine e(initRandomModel(ArchitectureOptions{}, 1234));
  return e;
}

TEST(Engine, MapHasTheDocumentedSizeAndRange) {
  MapF map;
  InferTiming t;
  engine2d().infer(exampleScene(), map, &t);
  ASSERT_EQ(map.rows(), kMapSize);
  ASSERT_EQ(map.cols(), kMapSize);
  EXPECT_TRUE((map.array() >= 0.0f).all() && (map.array() <= 1.0f).all());
  EXPECT_TRUE(map.allFinite());
  EXPECT_GT(t.forward_us, 0.0);
}

TEST(Engine, TheMapDependsOnTheScene) {
  const MapF a = engine2d().infer(exampleScene());
  Scene other = exampleScene();
  other.humans.push_back({9, -1.0, -1.0, 0.0});
  const MapF b = engine2d().infer(other);
  EXPECT_GT((a - b).cwiseAbs().maxCoeff(), 1e-4f);
}

TEST(Engine, TwoThreadsOnTheSameSceneGiveIdenticalMaps) {
  const Scene s = exampleScene();
  const MapF reference = engine2d().infer(s);
  MapF m1, m2;
  std::thread t1([&] {
    for (int k = 0; k < 20; ++k) engine2d().infer(s, m1);
  });
  std::thread t2([&] {
    for (int k = 0; k < 20; ++k) engine2d().infer(s, m2);
  });
  t1.join();
  t2.join();
  EXPECT_TRUE(m1 == reference);
  EXPECT_TRUE(m2 == reference);
}

TEST(Engine, BadSceneThrowsAndTheNextGoodOneIsServed) {
  Scene bad = exampleScene();
  bad.humans[1].x = std::nan("");
  EXPECT_THROW(engine2d().infer(bad), InvalidSceneError);
  EXPECT_TRUE(engine2d().infer(exampleScene()) == engine2d().infer(exampleScene()));
}

TEST(Engine, SteadyStateInferenceDoesNotAllocate) {
  if (!SNGNN2D_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocations are not counted under ASan";
  const Scene s = exampleScene();
  MapF map(kMapSize, kMapSize);
  for (int k = 0; k < 3; ++k) engine2d().infer(s, map);  // warm the workspace
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 10; ++k) engine2d().infer(s, map);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST(Engine, OneDimensionalModelScoresAtTheRoomNode) {
  ArchitectureOptions arch;
  arch.kind = ModelKind::Score1D;
  const Engine e(initRandomModel(arch, 7));
  const float s = e.score(exampleScene());
  EXPECT_GT(s, 0.0f);
  EXPECT_LT(s, 1.0f);
  EXPECT_THROW(e.infer(exampleScene()), ConfigError);
  EXPECT_THROW(engine2d().score(exampleScene()), ConfigError);
}

TEST(Engine, UntrainedModelIsAnnouncedThroughTheLogCallback) {
  std::string warning;
  EngineOptions opts;
  opts.log = [&](LogLevel level, const std::string& m) {
    if (level == LogLevel::Warning) warning = m;
  };
  const Engine e(initRandomModel(ArchitectureOptions{}, 3), opts);
  EXPECT_NE(warning.find("UNTRAINED"), std::string::npos);
}

TEST(Engine, MultiplyAddsCountTheDenseProducts) {
  const double macs = engine2d().multiplyAdds(exampleScene());
  // 8 layers of about 24 x 24 over ~3000 destination rows, plus two deconvolutions.
  EXPECT_GT(macs, 5e6);
  EXPECT_LT(macs, 5e7);
}

}  // namespace
}  // namespace sngnn2d
