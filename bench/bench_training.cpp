// bench_training: throughput of the 2D dataset bootstrap (one 73 x 73 map sampled from a 1D
// model = 5329 SNGNN-1D queries, batched) on one thread, for generated scenes; and the paper's
// speed comparison, one map from 5329 separate SNGNN-1D queries against one SNGNN-2D inference
// (the ratio of the two is the speed-up). Fixed seeds; timings do not depend on weight values.
#include <benchmark/benchmark.h>

#include "sngnn2d/engine.hpp"
#include "sngnn2d/training/bootstrap.hpp"
#include "sngnn2d/training/generator.hpp"

namespace {

struct BenchConfig {
  std::uint64_t model_seed = 1;
  std::uint64_t scene_seed = 2026;
};

void BM_SampleMap(benchmark::State& state) {
  sngnn2d::ArchitectureOptions arch;
  arch.kind = sngnn2d::ModelKind::Score1D;
  const sngnn2d::Model m = sngnn2d::initRandomModel(arch, BenchConfig{}.model_seed);
  sngnn2d::training::MapSampler sampler(m, static_cast<int>(state.range(0)));
  std::vector<sngnn2d::Scene> scenes;
  for (std::uint64_t k = 0; k < 16; ++k)
    scenes.push_back(sngnn2d::training::generateScene(BenchConfig{}.scene_seed, k));
  sngnn2d::MapF map;
  std::size_t k = 0;
  for (auto _ : state) {
    sampler.sample(scenes[k++ % scenes.size()], map);
    benchmark::DoNotOptimize(map.data());
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["queries/s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * sngnn2d::kMapCells, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SampleMap)->Arg(256)->Arg(1024)->Arg(5329)->Unit(benchmark::kMillisecond);

// The paper's comparison: one map from SNGNN-1D as 5329 separate queries (each the scene shifted
// to a cell, validated, built and run on its own), against one SNGNN-2D inference.
void BM_Map1DSeparateQueries(benchmark::State& state) {
  sngnn2d::ArchitectureOptions arch;
  arch.kind = sngnn2d::ModelKind::Score1D;
  const sngnn2d::Engine engine(sngnn2d::initRandomModel(arch, BenchConfig{}.model_seed));
  const sngnn2d::Scene scene = sngnn2d::training::generateScene(BenchConfig{}.scene_seed, 3);
  for (auto _ : state) {
    float sum = 0.0f;
    for (int r = 0; r < sngnn2d::kMapSize; ++r) {
      for (int c = 0; c < sngnn2d::kMapSize; ++c) {
        const sngnn2d::Point2 p = sngnn2d::cellCentre({r, c});
        sngnn2d::Scene s = scene;
        for (auto& h : s.humans) {
          h.x -= p.x();
          h.y -= p.y();
        }
        for (auto& o : s.objects) {
          o.x -= p.x();
          o.y -= p.y();
        }
        for (auto& q : s.room) q -= p;
        sum += engine.score(s);
      }
    }
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Map1DSeparateQueries)->Unit(benchmark::kMillisecond);

void BM_Map2DInference(benchmark::State& state) {
  const sngnn2d::Engine engine(sngnn2d::initRandomModel({}, BenchConfig{}.model_seed));
  const sngnn2d::Scene scene = sngnn2d::training::generateScene(BenchConfig{}.scene_seed, 3);
  sngnn2d::MapF map;
  for (auto _ : state) {
    engine.infer(scene, map);
    benchmark::DoNotOptimize(map.data());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Map2DInference)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
