// Engine::inferBatch (issue 16 item 2): several scenes' maps in one call must be the maps of
// one-by-one infer() calls, for batches of 1 to 16 scenes of different sizes, with the shipped
// static and velocity-aware models, a random model, the paper schema (no lattice fast path) and
// the rollout baseline; a bad scene makes the whole call throw and touches no map.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <new>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "allocation_counter.hpp"  // replaces operator new: this file only
#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/gemm.hpp"
#include "sngnn2d/layers.hpp"

namespace sngnn2d {
namespace {

const std::filesystem::path kModels = std::filesystem::path(SNGNN2D_SOURCE_DIR) / "models";

// Scene k of a seeded family: 0 to 15 humans (walking for the velocity-aware model), 0 to 5
// objects, interactions among them, with or without walls.
Scene randomScene(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> pos(-3.8, 3.8), ang(-M_PI, M_PI), vel(-1.2, 1.2);
  Scene s;
  const int humans = static_cast<int>(rng() % 16);
  const int objects = static_cast<int>(rng() % 6);
  for (int k = 0; k < humans; ++k) {
    s.humans.push_back({k + 1, pos(rng), pos(rng), ang(rng), vel(rng), vel(rng)});
  }
  for (int k = 0; k < objects; ++k) s.objects.push_back({100 + k, pos(rng), pos(rng), ang(rng)});
  for (int k = 0; k + 1 < humans; k += 2) {
    if (rng() % 2 == 0) s.interactions.push_back({k + 1, k + 2});
  }
  for (int k = 0; k < humans && k < objects; ++k) {
    if (rng() % 3 == 0) s.interactions.push_back({k + 1, 100 + k});
  }
  if (rng() % 4 != 0)
    s.room = {{-3.0, -4.5}, {4.0, -4.5}, {4.0, 1.0}, {2.0, 1.0}, {2.0, 4.5}, {-3.0, 4.5}};
  return s;
}

std::vector<Scene> scenes(std::size_t count, unsigned seed) {
  std::vector<Scene> out;
  for (std::size_t k = 0; k < count; ++k)
    out.push_back(randomScene(seed + static_cast<unsigned>(k)));
  // The extremes are always in a batch of more than two: an empty scene and 15 humans.
  if (count > 2) {
    out[0] = Scene{};
    out[1].humans.clear();
    for (int k = 0; k < 15; ++k)
      out[1].humans.push_back({k + 1, -3.0 + 0.4 * k, 0.3 * k - 2.0, 0.2 * k});
  }
  return out;
}

// Largest |a - b| over two maps.
double maxDiff(const MapF& a, const MapF& b) {
  return static_cast<double>((a - b).cwiseAbs().maxCoeff());
}

// Every batch size of the brief (and one past a chunk) against one-by-one calls. The AVX2 GEMM
// computes each row of C alike whatever the row count, so there the maps are bit for bit equal;
// the generic (Eigen) kernel is only held to 1e-6.
void expectBatchEqualsSingle(const Engine& engine, unsigned seed) {
  const bool exact = activeGemmKernel() == GemmKernel::Avx2Fma;
  for (std::size_t count : {1u, 2u, 5u, 9u, 16u}) {
    const std::vector<Scene> batch = scenes(count, seed + 100 * static_cast<unsigned>(count));
    const std::vector<MapF> maps = engine.inferBatch(batch);
    ASSERT_EQ(maps.size(), count);
    for (std::size_t s = 0; s < count; ++s) {
      const MapF one = engine.infer(batch[s]);
      ASSERT_EQ(maps[s].rows(), kMapSize);
      ASSERT_EQ(maps[s].cols(), kMapSize);
      const double d = maxDiff(maps[s], one);
      if (exact) {
        EXPECT_EQ(d, 0.0) << "batch of " << count << ", chunk " << engine.options().batch_chunk
                          << ", scene " << s << " (" << batch[s].humans.size() << " humans)";
      } else {
        EXPECT_LE(d, 1e-6) << "batch of " << count << ", scene " << s;
      }
    }
  }
}

// The default chunk and others: one by one, an odd one, and the whole batch in one pass.
void expectBatchEqualsSingle(const Model& model, unsigned seed) {
  for (int chunk : {EngineOptions{}.batch_chunk, 1, 3, 16}) {
    EngineOptions options;
    options.batch_chunk = chunk;
    expectBatchEqualsSingle(Engine(model, options), seed);
  }
}

TEST(InferBatch, ShippedStaticModelEqualsOneByOne) {
  const auto path = kModels / "sngnn2d.model";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no model at " << path;
  expectBatchEqualsSingle(loadModel(path), 1);
}

TEST(InferBatch, ShippedDynamicModelEqualsOneByOne) {
  const auto path = kModels / "sngnn2d-dynamic.model";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no model at " << path;
  expectBatchEqualsSingle(loadModel(path), 2);
}

TEST(InferBatch, RandomModelEqualsOneByOne) {
  expectBatchEqualsSingle(initRandomModel(ArchitectureOptions{}, 7), 3);
}

// The paper schema's layers have no lattice fast path: the batch goes graph by graph.
TEST(InferBatch, PaperSchemaEqualsOneByOne) {
  ArchitectureOptions arch;
  arch.schema = GraphSchema::Paper;
  expectBatchEqualsSingle(initRandomModel(arch, 8), 4);
}

TEST(InferBatch, RolloutEqualsOneByOne) {
  const auto path = kModels / "sngnn2d.model";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no model at " << path;
  EngineOptions options;
  options.rollout = PredictionOptions{};
  const Engine engine(loadModel(path), options);
  const std::vector<Scene> batch = scenes(5, 5);
  const std::vector<MapF> maps = engine.inferBatch(batch);
  for (std::size_t s = 0; s < batch.size(); ++s)
    EXPECT_EQ(maxDiff(maps[s], engine.infer(batch[s])), 0.0);
}

TEST(InferBatch, ReusedMapsOfAnotherSizeAreResized) {
  const Engine engine(initRandomModel(ArchitectureOptions{}, 9));
  const std::vector<Scene> batch = scenes(3, 6);
  std::vector<MapF> maps(3);
  maps[1] = MapF::Constant(kMapSize, kMapSize, -1.0f);
  engine.inferBatch(batch, maps);
  engine.inferBatch(batch, maps);  // a warm workspace gives the same
  for (std::size_t s = 0; s < batch.size(); ++s)
    EXPECT_LE(maxDiff(maps[s], engine.infer(batch[s])), 1e-6);
}

// Once the workspace has grown to the batch, a call into maps of the right size allocates
// nothing (the promise infer() makes, for a node calling it at a high rate).
TEST(InferBatch, SteadyStateBatchDoesNotAllocate) {
  if (!SNGNN2D_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocations are not counted under ASan";
  EngineOptions options;
  options.batch_chunk = 4;
  const Engine engine(initRandomModel(ArchitectureOptions{}, 17), options);
  const std::vector<Scene> batch = scenes(9, 30);
  std::vector<MapF> maps(batch.size(), MapF(kMapSize, kMapSize));
  for (int k = 0; k < 3; ++k) engine.inferBatch(batch, maps);  // warm the workspace
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 5; ++k) engine.inferBatch(batch, maps);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST(InferBatch, EmptyBatchIsFine) {
  const Engine engine(initRandomModel(ArchitectureOptions{}, 9));
  EXPECT_TRUE(engine.inferBatch(std::span<const Scene>{}).empty());
}

// One bad scene: the call throws InvalidSceneError naming the scene's index and carrying
// infer()'s own message, and no map of the batch is written.
TEST(InferBatch, ABadSceneThrowsForTheBatchAndTouchesNoMap) {
  const Engine engine(initRandomModel(ArchitectureOptions{}, 10));
  std::vector<Scene> batch = scenes(5, 11);
  batch[3].humans.push_back({77, std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0});
  std::string single;
  try {
    engine.infer(batch[3]);
  } catch (const InvalidSceneError& e) {
    single = e.what();
  }
  ASSERT_FALSE(single.empty()) << "infer() accepted the bad scene";
  std::vector<MapF> maps(5, MapF::Constant(kMapSize, kMapSize, 0.25f));
  try {
    engine.inferBatch(batch, maps);
    FAIL() << "inferBatch accepted a batch with a bad scene";
  } catch (const InvalidSceneError& e) {
    EXPECT_EQ(std::string(e.what()), "Engine::inferBatch: scene 3 of 5: " + single);
  }
  for (const MapF& m : maps) EXPECT_EQ((m.array() != 0.25f).count(), 0);
  // The engine is still usable afterwards (the workspace went back to the pool).
  batch[3] = Scene{};
  engine.inferBatch(batch, maps);
  EXPECT_LE(maxDiff(maps[3], engine.infer(Scene{})), 1e-6);
}

TEST(InferBatch, MismatchedSpansOneDimensionalModelsAndNoChunkAreRefused) {
  const Engine engine(initRandomModel(ArchitectureOptions{}, 12));
  const std::vector<Scene> batch = scenes(2, 13);
  std::vector<MapF> maps(3);
  EXPECT_THROW(engine.inferBatch(batch, maps), std::invalid_argument);
  ArchitectureOptions arch;
  arch.kind = ModelKind::Score1D;
  const Engine one_d(initRandomModel(arch, 14));
  EXPECT_THROW(one_d.inferBatch(batch), ConfigError);
  EngineOptions zero;
  zero.batch_chunk = 0;
  EXPECT_THROW(Engine(initRandomModel(ArchitectureOptions{}, 16), zero), ConfigError);
}

// Two threads batching on one engine at once each get their own workspace.
TEST(InferBatch, ConcurrentBatchesOnOneEngine) {
  const Engine engine(initRandomModel(ArchitectureOptions{}, 15));
  const std::vector<Scene> a = scenes(6, 20), b = scenes(7, 40);
  std::vector<MapF> ma, mb;
  std::thread t([&] {
    for (int r = 0; r < 5; ++r) ma = engine.inferBatch(a);
  });
  for (int r = 0; r < 5; ++r) mb = engine.inferBatch(b);
  t.join();
  for (std::size_t s = 0; s < a.size(); ++s) EXPECT_LE(maxDiff(ma[s], engine.infer(a[s])), 1e-6);
  for (std::size_t s = 0; s < b.size(); ++s) EXPECT_LE(maxDiff(mb[s], engine.infer(b[s])), 1e-6);
}

// The kernels under inferBatch, graph by graph against rgcnForward: an even grid (stacked
// Winograd, and the shared first-layer lattice) and an odd one (per-graph fallback).
TEST(RgcnForwardBatch, EqualsRgcnForwardPerGraph) {
  const Model m = initRandomModel(ArchitectureOptions{}, 21);
  for (int grid_n : {18, 5}) {
    GraphGeometry geo;
    geo.grid_n = grid_n;
    const GraphBuilder builder(geo);
    std::vector<Graph> graphs;
    for (unsigned k = 0; k < 3; ++k) graphs.push_back(builder.build(randomScene(50 + k)));
    const RgcnLayer layer = RgcnLayer::fromModel(m, 0, Activation::Elu);
    std::vector<RowMatrixXf> single, batched;
    std::vector<const Graph*> gp;
    std::vector<const float*> hp;
    std::vector<float*> op;
    std::vector<float> scratch;
    for (const Graph& g : graphs) {
      single.emplace_back(g.num_nodes, layer.out);
      rgcnForward(g, layer, ConstRowMap(g.features.data(), g.num_nodes, g.num_features),
                  RowMap(single.back().data(), g.num_nodes, layer.out), scratch);
      batched.emplace_back(g.num_nodes, layer.out);
    }
    for (std::size_t s = 0; s < graphs.size(); ++s) {
      gp.push_back(&graphs[s]);
      hp.push_back(graphs[s].features.data());
      op.push_back(batched[s].data());
    }
    // The first layer's lattice of the builder's grid, as the engine keeps it.
    const Graph empty = builder.build(Scene{});
    RowMatrixXf lattice(empty.num_nodes, layer.out);
    const bool has = rgcnLattice(
        empty, layer, ConstRowMap(empty.features.data(), empty.num_nodes, empty.num_features),
        RowMap(lattice.data(), empty.num_nodes, layer.out), scratch);
    const float* with_shared = has ? lattice.data() : nullptr;
    for (const float* shared : {static_cast<const float*>(nullptr), with_shared}) {
      rgcnForwardBatch(gp, layer, hp, op, scratch, shared);
      for (std::size_t s = 0; s < graphs.size(); ++s) {
        const double d = static_cast<double>((batched[s] - single[s]).cwiseAbs().maxCoeff());
        if (activeGemmKernel() == GemmKernel::Avx2Fma) {
          EXPECT_EQ(d, 0.0) << "grid " << grid_n << ", graph " << s;
        } else {
          EXPECT_LE(d, 1e-6) << "grid " << grid_n << ", graph " << s;
        }
      }
    }
    hp.pop_back();
    EXPECT_THROW(rgcnForwardBatch(gp, layer, hp, op, scratch), std::invalid_argument);
  }
}

TEST(DeconvForwardBatch, EqualsDeconvForwardPerImage) {
  const Model m = initRandomModel(ArchitectureOptions{}, 22);
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int size = m.header.grid_n;
  for (int d = 0; d < static_cast<int>(m.header.deconvs.size()); ++d) {
    const DeconvLayer layer = DeconvLayer::fromModel(m, d);
    const int count = 3, pixels = size * size, osize = layer.outputSize(size);
    RowMatrixXf in(count * pixels, layer.in_channels);
    for (Eigen::Index k = 0; k < in.size(); ++k) in.data()[k] = u(rng);
    std::vector<RowMatrixXf> batched(count, RowMatrixXf(osize * osize, layer.out_channels));
    std::vector<float*> op;
    for (RowMatrixXf& b : batched) op.push_back(b.data());
    std::vector<float> cols;
    deconvForwardBatch(layer, size, count, in.data(), op, cols);
    for (int s = 0; s < count; ++s) {
      RowMatrixXf one(osize * osize, layer.out_channels);
      deconvForward(
          layer, size,
          ConstRowMap(in.data() + static_cast<std::size_t>(s) * pixels * layer.in_channels, pixels,
                      layer.in_channels),
          RowMap(one.data(), one.rows(), one.cols()), cols);
      const double diff = static_cast<double>((batched[s] - one).cwiseAbs().maxCoeff());
      if (activeGemmKernel() == GemmKernel::Avx2Fma) {
        EXPECT_EQ(diff, 0.0) << "deconv " << d << ", image " << s;
      } else {
        EXPECT_LE(diff, 1e-6) << "deconv " << d << ", image " << s;
      }
    }
    EXPECT_THROW(deconvForwardBatch(layer, size, count + 1, in.data(), op, cols),
                 std::invalid_argument);
    size = osize;
  }
}

}  // namespace
}  // namespace sngnn2d
