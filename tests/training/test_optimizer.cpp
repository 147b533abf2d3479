// Adam, the learning-rate schedules, the data-parallel Trainer (accumulation, determinism across
// thread counts, overfitting a tiny 1D set), checkpoints (round trip, corrupt files), and a
// throughput report of forward + backward for the default 2D and 1D architectures.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <span>
#include <string>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/gemm.hpp"
#include "sngnn2d/graph.hpp"
#include "sngnn2d/model.hpp"
#include "sngnn2d/training/network.hpp"
#include "sngnn2d/training/optimizer.hpp"

namespace sngnn2d::training {
namespace {

// ---- Adam -----------------------------------------------------------------------------------

TEST(Adam, ConvergesOnAQuadratic) {
  // f(x) = 1/2 sum a_i (x_i - c_i)^2, badly conditioned (a from 0.1 to 10).
  const int n = 12;
  std::vector<float> a(n), c(n), x(n, 0.0f), g(n);
  for (int i = 0; i < n; ++i) {
    a[i] = 0.1f * std::pow(100.0f, static_cast<float>(i) / (n - 1));
    c[i] = std::sin(1.0f + i) * 2.0f;
  }
  Adam adam(n);
  LrSchedule schedule;
  schedule.kind = LrSchedule::Kind::Cosine;
  schedule.base_lr = 0.1;
  schedule.total_steps = 3000;
  for (int step = 0; step < 3000; ++step) {
    for (int i = 0; i < n; ++i) g[i] = a[i] * (x[i] - c[i]);
    adam.update(x, g, schedule.at(adam.step()));
  }
  for (int i = 0; i < n; ++i) EXPECT_NEAR(x[i], c[i], 1e-3) << "coordinate " << i;
  EXPECT_EQ(adam.step(), 3000u);
}

TEST(Adam, FirstTwoStepsMatchTheUpdateRule) {
  Adam adam(2);
  std::vector<float> p = {1.0f, -2.0f};
  const std::vector<float> g1 = {0.5f, -4.0f}, g2 = {-1.0f, 2.0f};
  const double lr = 0.01;
  adam.update(p, g1, lr);
  // Step 1: m_hat = g, v_hat = g^2, so each parameter moves by lr * g / (|g| + eps).
  EXPECT_NEAR(p[0], 1.0 - lr * 0.5 / (0.5 + 1e-8), 1e-6);  // float parameters
  EXPECT_NEAR(p[1], -2.0 + lr * 4.0 / (4.0 + 1e-8), 1e-6);
  std::vector<double> expected = {p[0], p[1]};
  adam.update(p, g2, lr);
  for (int i = 0; i < 2; ++i) {
    const double m = 0.9 * (0.1 * g1[i]) + 0.1 * g2[i];
    const double v = 0.999 * (0.001 * g1[i] * g1[i]) + 0.001 * g2[i] * g2[i];
    const double m_hat = m / (1 - 0.81), v_hat = v / (1 - 0.999 * 0.999);
    expected[i] -= lr * m_hat / (std::sqrt(v_hat) + 1e-8);
    EXPECT_NEAR(p[i], expected[i], 1e-6) << i;
  }
}

TEST(Adam, WeightDecayModesAndMask) {
  AdamOptions o;
  o.weight_decay = 0.1;
  Adam decoupled(3, o);
  std::vector<float> p = {1.0f, 2.0f, 3.0f};
  const std::vector<float> zero(3, 0.0f);
  const std::vector<std::uint8_t> mask = {1, 0, 1};
  decoupled.update(p, zero, 0.5, mask);
  EXPECT_FLOAT_EQ(p[0], 1.0f * (1.0f - 0.05f));  // AdamW: p -= lr * wd * p, no Adam move
  EXPECT_FLOAT_EQ(p[1], 2.0f);                   // masked out
  EXPECT_FLOAT_EQ(p[2], 3.0f * (1.0f - 0.05f));
  o.decoupled_weight_decay = false;  // L2: g += wd * p, then an Adam step of about lr
  Adam l2(1, o);
  std::vector<float> q = {1.0f};
  l2.update(q, std::vector<float>{0.0f}, 0.01);
  EXPECT_NEAR(q[0], 0.99f, 1e-6);
}

TEST(Adam, RejectsBadOptionsAndSizes) {
  AdamOptions o;
  o.beta1 = 1.0;
  EXPECT_THROW(Adam(3, o), ConfigError);
  o = {};
  o.eps = 0.0;
  EXPECT_THROW(Adam(3, o), ConfigError);
  Adam adam(3);
  std::vector<float> p(3), g(2);
  EXPECT_THROW(adam.update(p, g, 0.1), std::invalid_argument);
  EXPECT_THROW(adam.setState(1, std::vector<float>(2), std::vector<float>(3)),
               std::invalid_argument);
}

// ---- Schedules ------------------------------------------------------------------------------

TEST(LrSchedule, ValuesAtKnownSteps) {
  LrSchedule s;
  s.base_lr = 0.1;
  EXPECT_DOUBLE_EQ(s.at(0), 0.1);
  EXPECT_DOUBLE_EQ(s.at(123456), 0.1);
  s.kind = LrSchedule::Kind::Step;
  s.step_size = 10;
  s.gamma = 0.5;
  EXPECT_DOUBLE_EQ(s.at(9), 0.1);
  EXPECT_DOUBLE_EQ(s.at(10), 0.05);
  EXPECT_DOUBLE_EQ(s.at(25), 0.025);
  s.kind = LrSchedule::Kind::Cosine;
  s.total_steps = 110;
  s.warmup_steps = 10;
  s.min_lr = 0.01;
  EXPECT_DOUBLE_EQ(s.at(0), 0.01);  // warm-up: base * 1 / 10
  EXPECT_DOUBLE_EQ(s.at(4), 0.05);
  EXPECT_DOUBLE_EQ(s.at(10), 0.1);
  EXPECT_NEAR(s.at(60), 0.055, 1e-12);  // half way: (base + min) / 2
  EXPECT_DOUBLE_EQ(s.at(110), 0.01);
  EXPECT_DOUBLE_EQ(s.at(1000), 0.01);
  for (std::uint64_t k = 10; k < 110; ++k) EXPECT_GE(s.at(k), s.at(k + 1));
  EXPECT_EQ(lrScheduleKindFromString("cosine"), LrSchedule::Kind::Cosine);
  EXPECT_EQ(toString(LrSchedule::Kind::Step), "step");
  EXPECT_THROW(lrScheduleKindFromString("linear"), ConfigError);
}

TEST(LrSchedule, ValidateNamesTheField) {
  LrSchedule s;
  s.kind = LrSchedule::Kind::Cosine;
  try {
    s.validate();
    FAIL() << "cosine without total_steps was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("total_steps"), std::string::npos) << e.what();
  }
  s = {};
  s.base_lr = -1.0;
  EXPECT_THROW(s.validate(), ConfigError);
  s = {};
  s.kind = LrSchedule::Kind::Step;
  s.gamma = 1.5;
  EXPECT_THROW(s.validate(), ConfigError);
}

// ---- Data -----------------------------------------------------------------------------------

// Hand-made 1D scenes: k humans at a distance, a room, and a score that falls with the number
// of humans and their closeness (the kind of thing SNGNN-1D learns).
struct OneDimSet {
  std::vector<Graph> graphs;
  std::vector<Sample> samples;
};

OneDimSet handMadeOneDimSet(int count) {
  GraphGeometry geo;
  geo.with_grid = false;
  const GraphBuilder builder(geo);
  OneDimSet set;
  set.graphs.reserve(count);
  std::vector<float> scores;
  for (int s = 0; s < count; ++s) {
    Scene scene;
    const int humans = s % 5;
    const double dist = 0.6 + 0.35 * (s % 7);
    double closeness = 0.0;
    for (int h = 0; h < humans; ++h) {
      const double ang = 0.9 * h + 0.3 * s;
      const double d = dist + 0.4 * h;
      scene.humans.push_back({h + 1, d * std::cos(ang), d * std::sin(ang), ang + M_PI});
      closeness += std::exp(-d * d / 2.0);
    }
    if (s % 3 == 0) scene.objects.push_back({50, 1.5, -1.0, 0.0});
    if (humans >= 2 && s % 2 == 0) scene.interactions.push_back({1, 2});
    const double w = 3.0 + 0.2 * (s % 4);
    scene.room = {{-w, -w}, {w, -w}, {w, w + 0.5}, {-w, w + 0.5}};
    set.graphs.push_back(builder.build(scene));
    scores.push_back(
        static_cast<float>(std::clamp(0.9 - 0.08 * humans - 0.35 * closeness, 0.05, 1.0)));
  }
  for (int s = 0; s < count; ++s) set.samples.push_back({&set.graphs[s], nullptr, scores[s]});
  return set;
}

// A typical SocNav-like 2D scene: 6 humans (two pairs talking), 3 objects, an L-shaped room.
Scene typicalScene() {
  Scene s;
  s.humans = {{1, 1.2, 0.4, 2.8},   {2, 2.0, 0.9, -0.4}, {3, -1.5, 2.2, 0.3},
              {4, -0.8, -2.5, 1.9}, {5, 3.1, -1.8, 3.0}, {6, -2.9, 0.2, -1.2}};
  s.objects = {{10, 2.6, 2.6, 0.0}, {11, -2.0, -1.0, 1.0}, {12, 0.5, -3.0, 2.0}};
  s.interactions = {{1, 2}, {2, 1}, {3, 10}, {4, 6}};
  s.room = {{-4.5, -4.0}, {4.2, -4.0}, {4.2, 1.5}, {1.0, 1.5}, {1.0, 4.6}, {-4.5, 4.6}};
  return s;
}

std::vector<float> smoothTarget(int seed) {
  std::vector<float> t(kMapCells);
  for (int r = 0; r < kMapSize; ++r)
    for (int c = 0; c < kMapSize; ++c)
      t[static_cast<std::size_t>(r) * kMapSize + c] =
          0.5f + 0.4f * std::sin(0.1f * r + seed) * std::cos(0.13f * c - seed);
  return t;
}

// ---- Trainer --------------------------------------------------------------------------------

TEST(Trainer, OverfitsATinyOneDimensionalSet) {
  ArchitectureOptions arch;
  arch.kind = ModelKind::Score1D;  // widths 21, 24 x 7, 1
  const OneDimSet set = handMadeOneDimSet(20);
  TrainerOptions opt;
  opt.schedule.base_lr = 3e-3;
  opt.seed = 5;
  Trainer trainer(initRandomModel(arch, 17), opt);
  const double initial = trainer.evaluate(set.samples);
  double loss = initial;
  int steps = 0;
  while (steps < 800 && loss > initial / 10.0) {
    trainer.step(set.samples);  // full batch
    ++steps;
    if (steps % 20 == 0) loss = trainer.evaluate(set.samples);
  }
  loss = trainer.evaluate(set.samples);
  std::printf("[overfit] 1d loss %.5f -> %.5f (factor %.1f) in %d steps\n", initial, loss,
              initial / loss, steps);
  EXPECT_LT(loss, initial / 10.0) << "after " << steps << " steps";
}

TEST(Trainer, BatchGradientIsTheMeanOfSampleGradients) {
  ArchitectureOptions arch;
  arch.kind = ModelKind::Score1D;
  const OneDimSet set = handMadeOneDimSet(5);
  Trainer trainer(initRandomModel(arch, 3), TrainerOptions{});
  std::vector<float> batch_grad, g;
  const double batch_loss = trainer.computeGradient(set.samples, batch_grad);
  std::vector<double> mean(batch_grad.size(), 0.0);
  double mean_loss = 0.0;
  for (const Sample& s : set.samples) {
    mean_loss += trainer.computeGradient(std::span<const Sample>(&s, 1), g) / 5.0;
    for (std::size_t i = 0; i < g.size(); ++i) mean[i] += g[i] / 5.0;
  }
  EXPECT_NEAR(batch_loss, mean_loss, 1e-9);
  double diff = 0.0, ref = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i) {
    diff += (batch_grad[i] - mean[i]) * (batch_grad[i] - mean[i]);
    ref += mean[i] * mean[i];
  }
  EXPECT_LT(std::sqrt(diff / ref), 1e-6);
  EXPECT_GT(ref, 0.0);
}

// Runs `steps` steps on `samples` in batches of `batch` and returns the parameters.
std::vector<float> trainAndReturnParameters(const Model& init, TrainerOptions opt,
                                            const std::vector<Sample>& samples, int batch,
                                            int steps, std::vector<double>* losses) {
  Trainer trainer(init, opt);
  for (int s = 0; s < steps; ++s) {
    const std::size_t first = static_cast<std::size_t>(s * batch) % samples.size();
    const std::size_t n = std::min<std::size_t>(batch, samples.size() - first);
    const StepStats st = trainer.step(std::span<const Sample>(samples.data() + first, n));
    if (losses) losses->push_back(st.loss);
  }
  return trainer.network().parameters();
}

TEST(Trainer, OneAndTwoThreadsGiveBitwiseIdenticalResults2d) {
  const Model init = initRandomModel(ArchitectureOptions{}, 8);
  const GraphBuilder builder(GraphGeometry{});
  std::vector<Graph> graphs;
  std::vector<std::vector<float>> targets;
  Scene scene = typicalScene();
  for (int k = 0; k < 5; ++k) {
    scene.humans.resize(static_cast<std::size_t>(2 + k % 5));
    graphs.push_back(builder.build(scene));
    targets.push_back(smoothTarget(k));
  }
  std::vector<Sample> samples;
  for (int k = 0; k < 5; ++k) samples.push_back({&graphs[k], targets[k].data(), 0.0f});
  TrainerOptions opt;
  opt.schedule.base_lr = 1e-3;
  opt.max_grad_norm = 1.0;
  std::vector<double> l1, l2;
  opt.threads = 1;
  const auto p1 = trainAndReturnParameters(init, opt, samples, 5, 2, &l1);
  opt.threads = 2;
  const auto p2 = trainAndReturnParameters(init, opt, samples, 5, 2, &l2);
  ASSERT_EQ(p1.size(), p2.size());
  EXPECT_EQ(std::memcmp(p1.data(), p2.data(), p1.size() * sizeof(float)), 0);
  EXPECT_EQ(l1, l2);
  EXPECT_NE(p1, init.tensor("gnn.0.basis").data);  // it did train
}

TEST(Trainer, OneAndTwoThreadsGiveBitwiseIdenticalResults1d) {
  ArchitectureOptions arch;
  arch.kind = ModelKind::Score1D;
  const OneDimSet set = handMadeOneDimSet(20);
  TrainerOptions opt;
  opt.adam.weight_decay = 1e-3;
  std::vector<double> l1, l2, l3;
  opt.threads = 1;
  const auto p1 = trainAndReturnParameters(initRandomModel(arch, 4), opt, set.samples, 7, 6, &l1);
  opt.threads = 2;
  const auto p2 = trainAndReturnParameters(initRandomModel(arch, 4), opt, set.samples, 7, 6, &l2);
  opt.threads = 3;
  const auto p3 = trainAndReturnParameters(initRandomModel(arch, 4), opt, set.samples, 7, 6, &l3);
  EXPECT_EQ(std::memcmp(p1.data(), p2.data(), p1.size() * sizeof(float)), 0);
  EXPECT_EQ(std::memcmp(p1.data(), p3.data(), p1.size() * sizeof(float)), 0);
  EXPECT_EQ(l1, l2);
  EXPECT_EQ(l1, l3);
  // One sample per slot: again the same for 1 and 2 threads (and close to the grouped run).
  opt.samples_per_slot = 1;
  opt.threads = 1;
  const auto q1 =
      trainAndReturnParameters(initRandomModel(arch, 4), opt, set.samples, 7, 6, nullptr);
  opt.threads = 2;
  const auto q2 =
      trainAndReturnParameters(initRandomModel(arch, 4), opt, set.samples, 7, 6, nullptr);
  EXPECT_EQ(std::memcmp(q1.data(), q2.data(), q1.size() * sizeof(float)), 0);
  double worst = 0.0;
  for (std::size_t i = 0; i < q1.size(); ++i)
    worst = std::max(worst, std::abs(double(q1[i]) - p1[i]));
  EXPECT_LT(worst, 1e-4);
}

TEST(Trainer, ClipsAndReportsTheGradientNorm) {
  ArchitectureOptions arch;
  arch.kind = ModelKind::Score1D;
  const OneDimSet set = handMadeOneDimSet(4);
  TrainerOptions opt;
  opt.max_grad_norm = 1e-6;
  Trainer trainer(initRandomModel(arch, 6), opt);
  const StepStats s = trainer.step(set.samples);
  EXPECT_TRUE(s.clipped);
  EXPECT_GT(s.grad_norm, 1e-6);
  EXPECT_EQ(s.step, 1u);
  EXPECT_DOUBLE_EQ(s.lr, 1e-3);
}

TEST(Trainer, RejectsBadBatchesWithoutChangingAnything) {
  const Model m = initRandomModel(ArchitectureOptions{}, 9);
  Trainer trainer(m, TrainerOptions{});
  const Graph g = GraphBuilder(GraphGeometry{}).build(typicalScene());
  std::vector<Sample> batch = {{&g, nullptr, 0.0f}};  // a 2d sample without target
  EXPECT_THROW(trainer.step(batch), ConfigError);
  EXPECT_THROW(trainer.step({}), ConfigError);
  GraphGeometry geo;
  geo.with_grid = false;
  const Graph g1 = GraphBuilder(geo).build(typicalScene());
  const auto t = smoothTarget(0);
  batch = {{&g1, t.data(), 0.0f}};
  EXPECT_THROW(trainer.step(batch), ConfigError);
  EXPECT_EQ(trainer.stepCount(), 0u);
  EXPECT_EQ(trainer.model().tensor("gnn.0.basis").data, m.tensor("gnn.0.basis").data);
  TrainerOptions bad;
  bad.threads = 0;
  EXPECT_THROW(Trainer(m, bad), ConfigError);
}

// ---- Checkpoints ----------------------------------------------------------------------------

std::filesystem::path tempPath(const std::string& name) {
  return std::filesystem::path(::testing::TempDir()) /
         ("sngnn2d_" + std::to_string(::getpid()) + "_" + name);
}

TEST(Checkpoint, RoundTripResumesToTheIdenticalNextStep) {
  ArchitectureOptions arch;
  arch.kind = ModelKind::Score1D;
  const OneDimSet set = handMadeOneDimSet(12);
  TrainerOptions opt;
  opt.schedule.kind = LrSchedule::Kind::Cosine;
  opt.schedule.total_steps = 50;
  opt.schedule.warmup_steps = 2;
  opt.adam.weight_decay = 1e-2;
  opt.seed = 77;
  const std::span<const Sample> first(set.samples.data(), 6), second(set.samples.data() + 6, 6);
  Trainer a(initRandomModel(arch, 1), opt);
  a.step(first);
  a.step(second);
  a.rng()();  // the RNG state is part of the checkpoint
  const auto path = tempPath("roundtrip.ckpt");
  a.saveCheckpoint(path, {{"epoch", "3"}, {"next_sample", "12"}});
  const StepStats sa = a.step(first);
  const std::uint64_t ra = a.rng()();

  Trainer b(initRandomModel(arch, 2), opt);  // other initial weights: all overwritten
  const auto meta = b.loadCheckpoint(path);
  EXPECT_EQ(meta.at("epoch"), "3");
  EXPECT_EQ(meta.at("next_sample"), "12");
  EXPECT_EQ(b.stepCount(), 2u);
  const StepStats sb = b.step(first);
  EXPECT_EQ(sa.loss, sb.loss);
  EXPECT_EQ(sa.lr, sb.lr);
  EXPECT_EQ(b.rng()(), ra);
  const auto& pa = a.network().parameters();
  const auto& pb = b.network().parameters();
  ASSERT_EQ(pa.size(), pb.size());
  EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(float)), 0);
  std::filesystem::remove(path);
}

TEST(Checkpoint, RejectsCorruptTruncatedAndForeignFiles) {
  ArchitectureOptions arch;
  arch.kind = ModelKind::Score1D;
  Trainer trainer(initRandomModel(arch, 1), TrainerOptions{});
  const std::vector<std::uint8_t> good = saveCheckpointToBytes(trainer.state({{"k", "v"}}));
  EXPECT_NO_THROW(loadCheckpointFromBytes(good));
  const auto expectError = [](std::vector<std::uint8_t> bytes, const std::string& needle) {
    try {
      loadCheckpointFromBytes(bytes);
      ADD_FAILURE() << "accepted a bad checkpoint (expected '" << needle << "')";
    } catch (const CheckpointError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  auto bad = good;
  bad[0] = 'X';
  expectError(bad, "magic");
  bad = good;
  bad[8] = 2;  // version 2
  expectError(bad, "version 2");
  bad = good;
  bad[bad.size() / 2] ^= 0x40;
  expectError(bad, "CRC");
  bad.assign(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.size() / 3));
  expectError(bad, "CRC");  // a truncated file fails its CRC first
  expectError(std::vector<std::uint8_t>(good.begin(), good.begin() + 10), "too short");
  // A checkpoint of another architecture does not restore.
  Trainer other(initRandomModel(ArchitectureOptions{}, 1), TrainerOptions{});
  EXPECT_THROW(other.restore(loadCheckpointFromBytes(good)), CheckpointError);
  EXPECT_THROW(loadCheckpoint(tempPath("does_not_exist.ckpt")), CheckpointError);
}

// ---- Throughput -----------------------------------------------------------------------------

// Forward + backward of single samples on one thread (Network::lossAndGradient), and a full
// Trainer step on 2 threads for the 2D model. Informational: prints samples/s, asserts nothing
// about speed.
TEST(Throughput, ReportsForwardBackwardSamplesPerSecond) {
  const Scene scene = typicalScene();
  const auto measure = [](const char* label, const Network<float>& net, const Sample& sample,
                          int reps) {
    Workspace<float> ws;
    std::vector<float> expanded(net.layout().numExpanded(), 0.0f);
    net.lossAndGradient(sample, ws, expanded.data());  // warm up the workspace
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < reps; ++k) net.forward(*sample.graph, ws);
    const double fwd = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < reps; ++k) net.lossAndGradient(sample, ws, expanded.data());
    const double both =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "[throughput] %s (%d nodes): forward %.0f samples/s, forward+backward %.0f samples/s"
        " (%.3f ms)\n",
        label, sample.graph->num_nodes, reps / fwd, reps / both, 1e3 * both / reps);
  };
  std::printf("[throughput] gemm kernel: %s\n", toString(activeGemmKernel()));
  const Model m2 = initRandomModel(ArchitectureOptions{}, 1);
  const Graph g2 = GraphBuilder(GraphGeometry{}).build(scene);
  const auto target = smoothTarget(1);
  const Network<float> net2(m2);
  measure("2d default", net2, Sample{&g2, target.data(), 0.0f}, 150);
  ArchitectureOptions arch1;
  arch1.kind = ModelKind::Score1D;
  GraphGeometry geo1;
  geo1.with_grid = false;
  const Graph g1 = GraphBuilder(geo1).build(scene);
  const Network<float> net1(initRandomModel(arch1, 1));
  measure("1d default", net1, Sample{&g1, nullptr, 0.5f}, 3000);

  std::vector<Sample> batch(16, Sample{&g2, target.data(), 0.0f});
  for (int threads : {1, 2}) {
    TrainerOptions opt;
    opt.threads = threads;
    Trainer trainer(m2, opt);
    trainer.step(batch);
    const auto t0 = std::chrono::steady_clock::now();
    const int steps = 4;
    for (int s = 0; s < steps; ++s) trainer.step(batch);
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("[throughput] 2d Trainer::step, batch 16, %d thread(s): %.0f samples/s\n", threads,
                steps * 16 / t);
  }
}

}  // namespace
}  // namespace sngnn2d::training
