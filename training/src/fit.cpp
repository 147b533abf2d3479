#include "sngnn2d/training/fit.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <utility>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/base/parallel.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/training/eval.hpp"
#include "sngnn2d/types.hpp"

namespace sngnn2d::training {
namespace {

using Clock = std::chrono::steady_clock;

double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Builds the graphs of `indices` into `graphs` and the samples pointing at them.
void makeSamples(const GraphBuilder& builder, const Dataset& data,
                 const std::vector<std::size_t>& indices, std::vector<Graph>& graphs,
                 std::vector<Sample>& samples) {
  if (graphs.size() < indices.size()) graphs.resize(indices.size());
  samples.clear();
  for (std::size_t k = 0; k < indices.size(); ++k) {
    const std::size_t i = indices[k];
    builder.build(data.scenes[i], graphs[k]);
    Sample s;
    s.graph = &graphs[k];
    if (data.isMap()) {
      s.target_map = data.maps.data() + i * kMapCells;
    } else {
      s.target_score = data.scores[i];
    }
    samples.push_back(s);
  }
}

void checkData(const Dataset& d, const char* which) {
  if (d.scenes.empty()) throw ConfigError(std::string("fit: the ") + which + " set is empty");
  const bool ok =
      d.isMap() ? d.maps.size() == d.scenes.size() * kMapCells : d.scores.size() == d.scenes.size();
  if (!ok)
    throw ConfigError(std::string("fit: the ") + which + " set's targets do not match its scenes");
}

}  // namespace

void FitOptions::validate() const {
  constexpr const char* kWhere = "FitOptions";
  check::that(epochs >= 1, kWhere, "epochs", epochs, "must be >= 1");
  check::that(batch_size >= 1, kWhere, "batch_size", batch_size, "must be >= 1");
  check::that(patience >= 1, kWhere, "patience", patience, "must be >= 1");
  check::nonNegative(min_delta, kWhere, "min_delta");
  check::nonNegative(max_seconds, kWhere, "max_seconds");
  if (out_dir.empty()) throw ConfigError("FitOptions: out_dir is empty");
}

double evaluateDataset(Trainer& trainer, const GraphBuilder& builder, const Dataset& data) {
  std::vector<Graph> graphs;
  std::vector<Sample> samples;
  std::vector<std::size_t> idx;
  double sum = 0.0;
  constexpr std::size_t kChunk = 512;
  for (std::size_t first = 0; first < data.size(); first += kChunk) {
    idx.clear();
    for (std::size_t i = first; i < std::min(data.size(), first + kChunk); ++i) idx.push_back(i);
    makeSamples(builder, data, idx, graphs, samples);
    sum += trainer.evaluate(samples) * static_cast<double>(samples.size());
  }
  return sum / static_cast<double>(data.size());
}

FitResult fit(Trainer& trainer, const GraphBuilder& builder, const Dataset& train,
              const Dataset& dev, const FitOptions& options) {
  options.validate();
  checkData(train, "training");
  checkData(dev, "dev");
  std::filesystem::create_directories(options.out_dir);
  const auto ckpt = options.out_dir / "last.ckpt";
  const auto best_path = options.out_dir / "best.model";
  const auto log_path = options.out_dir / "log.jsonl";
  const auto start = Clock::now();

  FitResult result;
  int bad_epochs = 0;
  double best = INFINITY;
  if (options.resume && std::filesystem::exists(ckpt)) {
    const auto meta = trainer.loadCheckpoint(ckpt);
    result.epochs_run = std::stoi(meta.at("epoch"));
    best = std::stod(meta.at("best_dev_loss"));
    result.best_epoch = std::stoi(meta.at("best_epoch"));
    bad_epochs = std::stoi(meta.at("bad_epochs"));
    std::cerr << options.name << ": resumed from " << ckpt << " after epoch " << result.epochs_run
              << " (best dev " << best << " at epoch " << result.best_epoch << ")\n";
  } else {
    std::ofstream(log_path, std::ios::trunc);  // a fresh run starts a fresh log
  }

  std::vector<std::size_t> order(train.size());
  std::vector<Graph> graphs;
  std::vector<Sample> samples;
  std::vector<std::size_t> batch;
  const std::size_t per_epoch =
      (train.size() + options.batch_size - 1) / static_cast<std::size_t>(options.batch_size);
  while (result.epochs_run < options.epochs && bad_epochs < options.patience) {
    const int epoch = result.epochs_run + 1;
    const auto t0 = Clock::now();
    auto last_report = t0;
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), trainer.rng());
    double loss_sum = 0.0;
    std::size_t seen = 0;
    for (std::size_t b = 0; b < per_epoch; ++b) {
      batch.assign(order.begin() + b * options.batch_size,
                   order.begin() + std::min(train.size(), (b + 1) * options.batch_size));
      makeSamples(builder, train, batch, graphs, samples);
      const StepStats st = trainer.step(samples);
      loss_sum += st.loss * static_cast<double>(samples.size());
      seen += samples.size();
      if (secondsSince(last_report) > 10.0) {
        last_report = Clock::now();
        const double rate = seen / secondsSince(t0);
        std::cerr << options.name << ": epoch " << epoch << " " << seen << "/" << train.size()
                  << ", " << static_cast<int>(rate) << " samples/s, loss " << loss_sum / seen
                  << ", lr " << st.lr << ", epoch ETA "
                  << static_cast<int>((train.size() - seen) / std::max(rate, 1e-9)) << " s\n";
      }
    }
    const double train_loss = loss_sum / static_cast<double>(seen);
    const double dev_loss = evaluateDataset(trainer, builder, dev);
    const double secs = secondsSince(t0);
    result.epochs_run = epoch;
    result.last_train_loss = train_loss;
    if (dev_loss < best - options.min_delta) {
      best = dev_loss;
      result.best_epoch = epoch;
      bad_epochs = 0;
      Model m = trainer.model();
      m.header.trained = true;
      m.header.metadata["best_epoch"] = std::to_string(epoch);
      m.header.metadata["dev_loss"] = std::to_string(dev_loss);
      saveModel(m, best_path);
    } else {
      ++bad_epochs;
    }
    trainer.saveCheckpoint(ckpt, {{"epoch", std::to_string(epoch)},
                                  {"best_dev_loss", std::to_string(best)},
                                  {"best_epoch", std::to_string(result.best_epoch)},
                                  {"bad_epochs", std::to_string(bad_epochs)}});
    nlohmann::json line = {{"epoch", epoch},
                           {"train_loss", train_loss},
                           {"dev_loss", dev_loss},
                           {"best_dev_loss", best},
                           {"lr", trainer.options().schedule.at(trainer.stepCount())},
                           {"step", trainer.stepCount()},
                           {"seconds", secs},
                           {"samples_per_s", seen / secs}};
    std::ofstream(log_path, std::ios::app) << line.dump() << "\n";
    std::cerr << options.name << ": epoch " << epoch << " train " << train_loss << " dev "
              << dev_loss << (result.best_epoch == epoch ? " (best)" : "") << ", " << secs << " s, "
              << static_cast<int>(seen / secs) << " samples/s\n";
    if (options.max_seconds > 0 && secondsSince(start) > options.max_seconds) {
      result.out_of_time = true;
      break;
    }
  }
  result.early_stopped = bad_epochs >= options.patience;
  result.best_dev_loss = best;
  result.seconds = secondsSince(start);
  return result;
}

// ---- The trainers' recipe -------------------------------------------------------------------

std::string TrainJob::name() const {
  return kind == ModelKind::Map2D ? "train-2d" : "train-1d";
}

void TrainJob::validate() const {
  constexpr const char* kWhere = "TrainJob";
  check::that(epochs >= 1, kWhere, "epochs", epochs, "must be >= 1");
  check::that(batch >= 1, kWhere, "batch", batch, "must be >= 1");
  check::that(patience >= 1, kWhere, "patience", patience, "must be >= 1");
  check::positive(lr, kWhere, "lr");
  check::nonNegative(min_lr, kWhere, "min_lr");
  check::nonNegative(weight_decay, kWhere, "weight_decay");
  check::nonNegative(max_grad_norm, kWhere, "max_grad_norm");
  check::nonNegative(max_minutes, kWhere, "max_minutes");
  check::inRange(threads, 0, 256, kWhere, "threads");
  if (out_dir.empty()) throw ConfigError("TrainJob: out_dir is empty");
  if (!extra_train.empty() && kind != ModelKind::Map2D) {
    throw ConfigError("TrainJob: extra_train ('" + extra_train.front().string() +
                      "') is for 2d jobs (bootstrap folders) only");
  }
}

TrainData loadTrainData(const TrainJob& job) {
  job.validate();
  TrainData d;
  if (job.kind == ModelKind::Map2D) {
    d.train = bootstrapDataset(job.train, job.limit, job.mirror_maps);
    for (const std::filesystem::path& extra : job.extra_train) {
      Dataset more = bootstrapDataset(extra, 0, job.mirror_maps);
      if (more.size() == 0) {
        throw ConfigError("loadTrainData: '" + extra.string() + "' holds no usable samples");
      }
      d.train.scenes.insert(d.train.scenes.end(), std::make_move_iterator(more.scenes.begin()),
                            std::make_move_iterator(more.scenes.end()));
      d.train.maps.insert(d.train.maps.end(), more.maps.begin(), more.maps.end());
    }
    d.dev = bootstrapDataset(job.dev);
  } else {
    SocNav1Dataset train = socnavDataset(job.train, job.mirror, job.limit);
    SocNav1Dataset dev = socnavDataset(job.dev);
    d.train = std::move(train.data);
    d.dev = std::move(dev.data);
    d.skipped_lines = std::move(train.skipped_lines);
    d.skipped_lines.insert(d.skipped_lines.end(), dev.skipped_lines.begin(),
                           dev.skipped_lines.end());
  }
  for (const auto& [set, path] : {std::pair{&d.train, &job.train}, std::pair{&d.dev, &job.dev}}) {
    if (set->size() == 0) {
      throw ConfigError("loadTrainData: '" + path->string() + "' holds no usable " +
                        (job.kind == ModelKind::Map2D ? "samples" : "rated scenes"));
    }
  }
  return d;
}

Model widenToSchema(const Model& model, GraphSchema schema) {
  const int from = model.header.graph_schema;
  if (from == static_cast<int>(schema)) return model;
  if (from == static_cast<int>(GraphSchema::Paper) || schema == GraphSchema::Paper) {
    // Another graph (30 relations, other features and scales), not more inputs: no weights carry
    // over. A paper model starts from random weights or from a paper --init.
    throw ConfigError("widenToSchema: a model of graph schema " + describeGraphSchema(from) +
                      " cannot be made one of schema " +
                      describeGraphSchema(static_cast<int>(schema)) +
                      ": the paper schema is another graph (30 relations, the authors' features), "
                      "so train it from random weights or from a model of schema 3");
  }
  if (from != static_cast<int>(GraphSchema::Static) || schema != GraphSchema::Dynamic) {
    throw ConfigError("widenToSchema: a model of graph schema " + describeGraphSchema(from) +
                      " cannot be made one of schema " +
                      describeGraphSchema(static_cast<int>(schema)) +
                      " (only static to dynamic, which adds inputs)");
  }
  model.check();
  Model out = model;
  const int in = model.header.gnn_widths.front();
  const int wide = numFeatures(schema);
  const int width = model.header.gnn_widths[1];
  out.header.graph_schema = static_cast<int>(schema);
  out.header.gnn_widths.front() = wide;
  // [B, in, out] and [in, out], row-major: the new input rows (the last ones) are zero.
  const auto widen = [&](const Tensor& t, std::uint32_t blocks) {
    Tensor w;
    w.dims = t.dims;
    w.dims[w.dims.size() - 2] = static_cast<std::uint32_t>(wide);
    w.data.assign(static_cast<std::size_t>(blocks) * wide * width, 0.0f);
    for (std::uint32_t b = 0; b < blocks; ++b) {
      std::copy_n(t.data.begin() + static_cast<std::ptrdiff_t>(b) * in * width,
                  static_cast<std::size_t>(in) * width,
                  w.data.begin() + static_cast<std::ptrdiff_t>(b) * wide * width);
    }
    return w;
  };
  const Tensor& basis = model.tensor("gnn.0.basis");
  out.tensors["gnn.0.basis"] = widen(basis, basis.dims[0]);
  out.tensors["gnn.0.self"] = widen(model.tensor("gnn.0.self"), 1);
  out.check();
  return out;
}

Model initialModel(const TrainJob& job) {
  Model init;
  if (!job.init.empty()) {
    init = loadModel(job.init);
    if (init.header.kind != job.kind) {
      throw ConfigError("initialModel: '" + job.init.string() + "' is a " +
                        toString(init.header.kind) + " model; " + job.name() + " needs a " +
                        toString(job.kind) + " model");
    }
    try {
      init = widenToSchema(init, job.schema);
    } catch (const ConfigError& e) {
      throw ConfigError("initialModel: '" + job.init.string() + "': " + e.what());
    }
  } else {
    ArchitectureOptions arch = job.arch;
    arch.kind = job.kind;
    arch.schema = job.schema;
    init = initRandomModel(arch, job.seed);
  }
  init.header.name = job.kind == ModelKind::Map2D ? "sngnn2d" : "sngnn1d";
  init.header.version = job.name() + "-seed-" + std::to_string(job.seed);
  std::string trained_on = job.train.string();
  for (const std::filesystem::path& extra : job.extra_train) trained_on += " + " + extra.string();
  init.header.metadata["trained_on"] = trained_on;
  init.header.metadata["note"] = "";
  return init;
}

TrainSummary runTraining(const TrainJob& job, const TrainData& data, const Model& initial) {
  job.validate();
  if (initial.header.kind != job.kind) {
    throw ConfigError("runTraining: the initial model is a " + toString(initial.header.kind) +
                      " model; " + job.name() + " needs a " + toString(job.kind) + " model");
  }
  TrainerOptions opt;
  opt.threads = job.threads > 0 ? job.threads : std::min(defaultThreadCount(), 256);
  opt.seed = job.seed;
  opt.adam.weight_decay = job.weight_decay;
  opt.max_grad_norm = job.max_grad_norm;
  const std::uint64_t batch = static_cast<std::uint64_t>(job.batch);
  const std::uint64_t per_epoch = (data.train.size() + batch - 1) / batch;
  opt.schedule.kind = LrSchedule::Kind::Cosine;
  opt.schedule.base_lr = job.lr;
  opt.schedule.min_lr = std::min(job.min_lr, job.lr);
  opt.schedule.warmup_steps = std::min<std::uint64_t>(per_epoch, 500);
  opt.schedule.total_steps = per_epoch * static_cast<std::uint64_t>(job.epochs) + 1;
  Trainer trainer(initial, opt);
  const GraphBuilder builder(graphGeometryOf(initial.header));
  FitOptions fo;
  fo.epochs = job.epochs;
  fo.batch_size = job.batch;
  fo.patience = job.patience;
  fo.max_seconds = job.max_minutes * 60.0;
  fo.out_dir = job.out_dir;
  fo.name = job.name();
  TrainSummary summary;
  summary.fit = fit(trainer, builder, data.train, data.dev, fo);
  // The final figures with the deployed path (the engine) on the best model; the 1d training
  // figure on the scenes as rated, without their mirrored copies.
  summary.model = job.out_dir / "best.model";
  const Engine engine(loadModel(summary.model));
  const bool mirrored = job.kind == ModelKind::Score1D ? job.mirror : job.mirror_maps;
  if (mirrored) {
    Dataset plain;
    for (std::size_t i = 0; i < data.train.size(); i += 2) {  // scene, mirrored scene, ...
      plain.scenes.push_back(data.train.scenes[i]);
      if (data.train.isMap()) {
        const auto* map = data.train.maps.data() + i * kMapCells;
        plain.maps.insert(plain.maps.end(), map, map + kMapCells);
      } else {
        plain.scores.push_back(data.train.scores[i]);
      }
    }
    summary.train_mse = engineMse(engine, plain);
  } else {
    summary.train_mse = engineMse(engine, data.train);
  }
  summary.dev_mse = engineMse(engine, data.dev);
  return summary;
}

}  // namespace sngnn2d::training
