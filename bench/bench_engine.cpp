// bench_engine: graph build and forward pass timed separately, single thread, for scenes with
// 0, 5 and 15 humans. Reports maps/s (items) and multiply-adds/s (counter "MAC/s").
// Fixed seeds; the model is seeded random weights of the default architecture unless
// SNGNN2D_BENCH_MODEL names a model file (timings do not depend on the weights' values).
// BM_ForwardBatch / BM_ForwardSingles: maps/s of Engine::inferBatch against one-by-one calls.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <vector>

#include "sngnn2d/engine.hpp"

namespace {

using sngnn2d::Scene;

struct BenchConfig {
  std::uint64_t model_seed = 1;
  unsigned scene_seed = 2026;
};

Scene sceneWithHumans(int humans, unsigned seed) {
  std::mt19937 rng(seed + humans);
  std::uniform_real_distribution<double> pos(-3.5, 3.5), ang(-M_PI, M_PI);
  Scene s;
  for (int k = 0; k < humans; ++k) s.humans.push_back({k + 1, pos(rng), pos(rng), ang(rng)});
  for (int k = 0; k < humans / 3; ++k) s.objects.push_back({100 + k, pos(rng), pos(rng), ang(rng)});
  for (int k = 0; k + 1 < humans; k += 3) s.interactions.push_back({k + 1, k + 2});
  // A 7 m x 9 m room (about SocNav1's median) with a notch: 6 corners, 8 wall segments.
  s.room = {{-3.0, -4.5}, {4.0, -4.5}, {4.0, 1.0}, {2.0, 1.0}, {2.0, 4.5}, {-3.0, 4.5}};
  return s;
}

sngnn2d::Model benchModel() {
  if (const char* path = std::getenv("SNGNN2D_BENCH_MODEL")) return sngnn2d::loadModel(path);
  return sngnn2d::initRandomModel({}, BenchConfig{}.model_seed);
}

const sngnn2d::Engine& engine() {
  static const sngnn2d::Engine e = [] {
    if (const char* path = std::getenv("SNGNN2D_BENCH_MODEL")) {
      return sngnn2d::Engine(sngnn2d::loadModel(path));
    }
    return sngnn2d::Engine(sngnn2d::initRandomModel({}, BenchConfig{}.model_seed));
  }();
  return e;
}

void BM_GraphBuild(benchmark::State& state) {
  const Scene s = sceneWithHumans(static_cast<int>(state.range(0)), BenchConfig{}.scene_seed);
  sngnn2d::Graph g;
  for (auto _ : state) {
    engine().graphBuilder().build(s, g);
    benchmark::DoNotOptimize(g.features.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["nodes"] = g.num_nodes;
  state.counters["edges"] = static_cast<double>(g.numEdges());
}

void BM_Forward(benchmark::State& state) {
  const Scene s = sceneWithHumans(static_cast<int>(state.range(0)), BenchConfig{}.scene_seed);
  const sngnn2d::Graph g = engine().graphBuilder().build(s);
  sngnn2d::MapF map(sngnn2d::kMapSize, sngnn2d::kMapSize);
  for (auto _ : state) {
    engine().forward(g, map);
    benchmark::DoNotOptimize(map.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["MAC/s"] = benchmark::Counter(engine().multiplyAdds(s) * state.iterations(),
                                               benchmark::Counter::kIsRate);
  state.counters["MAC/map"] = engine().multiplyAdds(s);
}

void BM_InferEndToEnd(benchmark::State& state) {
  const Scene s = sceneWithHumans(static_cast<int>(state.range(0)), BenchConfig{}.scene_seed);
  sngnn2d::MapF map(sngnn2d::kMapSize, sngnn2d::kMapSize);
  for (auto _ : state) {
    engine().infer(s, map);
    benchmark::DoNotOptimize(map.data());
  }
  state.SetItemsProcessed(state.iterations());
}

// The batched forward of issue 16 item 2 (Engine::inferBatch) against one-by-one infer() calls
// on the same scenes: B scenes of 0 to 15 humans (cycling 0, 5, 10, 15, 3, 8, 13, 1, ...),
// validation and graph build included on both sides. Items are maps. On 2 threads each thread
// has its own engine (the engine has no threaded option; two engines is how a node with two
// workers would run), timed in wall time.
std::vector<Scene> batchScenes(int count) {
  std::vector<Scene> out;
  for (int k = 0; k < count; ++k)
    out.push_back(sceneWithHumans((5 * k) % 16, BenchConfig{}.scene_seed));
  return out;
}

// Args: batch size B, EngineOptions::batch_chunk.
void BM_ForwardBatch(benchmark::State& state) {
  const std::vector<Scene> scenes = batchScenes(static_cast<int>(state.range(0)));
  std::vector<sngnn2d::MapF> maps(scenes.size(),
                                  sngnn2d::MapF(sngnn2d::kMapSize, sngnn2d::kMapSize));
  sngnn2d::EngineOptions options;
  options.batch_chunk = static_cast<int>(state.range(1));
  const sngnn2d::Engine e(benchModel(), options);
  for (auto _ : state) {
    e.inferBatch(scenes, maps);
    benchmark::DoNotOptimize(maps.back().data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_ForwardSingles(benchmark::State& state) {
  const std::vector<Scene> scenes = batchScenes(static_cast<int>(state.range(0)));
  std::vector<sngnn2d::MapF> maps(scenes.size(),
                                  sngnn2d::MapF(sngnn2d::kMapSize, sngnn2d::kMapSize));
  const sngnn2d::Engine e(benchModel());
  for (auto _ : state) {
    for (std::size_t k = 0; k < scenes.size(); ++k) e.infer(scenes[k], maps[k]);
    benchmark::DoNotOptimize(maps.back().data());
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
}

BENCHMARK(BM_GraphBuild)->Arg(0)->Arg(5)->Arg(15)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_Forward)->Arg(0)->Arg(5)->Arg(15)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_InferEndToEnd)->Arg(0)->Arg(5)->Arg(15)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ForwardSingles)->Arg(1)->Arg(8)->Arg(16)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ForwardBatch)
    ->Args({1, 1})
    ->Args({8, 1})
    ->Args({8, 2})
    ->Args({8, 4})
    ->Args({8, 8})
    ->Args({16, 2})
    ->Args({16, 16})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ForwardSingles)->Arg(8)->Threads(2)->UseRealTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ForwardBatch)
    ->Args({8, 2})
    ->Args({8, 8})
    ->Threads(2)
    ->UseRealTime()
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
