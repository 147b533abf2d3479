// `sngnn2d train-1d` and `sngnn2d train-2d`: the two trainers (training/fit.hpp).
//
//   sngnn2d train-1d --train FILE.jsonl --dev FILE.jsonl --out DIR [options]
//       SNGNN-1D on SocNav1 ratings: target score / 100, the dataset's mirror augmentation
//       (left-right) on the training set, early stopping on the dev set.
//   sngnn2d train-2d --train DIR --dev DIR --out DIR [options]
//       SNGNN-2D on bootstrapped maps (folders written by `sngnn2d bootstrap`).
//
// Both write DIR/best.model, DIR/last.ckpt (resume by running the same command again),
// DIR/log.jsonl (one line per epoch) and print a JSON summary on stdout.
#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "commands.hpp"
#include "sngnn2d/engine.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/socnav1.hpp"
#include "sngnn2d/training/bootstrap.hpp"
#include "sngnn2d/training/fit.hpp"

namespace sngnn2d::cli {
namespace {

struct TrainArgs {
  std::string train, dev, out, init;
  int epochs = 40;
  int batch = 32;
  double lr = 1e-3;
  double min_lr = 1e-5;
  double weight_decay = 0.0;
  std::uint64_t seed = 1;
  int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::vector<int> hidden_widths = ArchitectureOptions{}.hidden_widths;
  int out_channels = ArchitectureOptions{}.gnn_out_channels;
  int bases = ArchitectureOptions{}.num_bases;
  int deconv_channels = ArchitectureOptions{}.deconv1_channels;
  std::string activation = "elu";
  int patience = 6;
  double max_minutes = 0.0;
  bool no_mirror = false;
  std::size_t limit = 0;  // 0: all
};

training::Dataset socnavDataset(const std::string& path, bool mirror, std::size_t limit) {
  training::Dataset d;
  std::size_t bad = 0;
  for (const SocNav1Record& rec : readSocNav1File(path)) {
    if (limit && d.scenes.size() >= limit * (mirror ? 2 : 1)) break;
    if (!rec.scene || !rec.scene->score || checkScene(*rec.scene)) {
      ++bad;
      continue;
    }
    d.scenes.push_back(*rec.scene);
    d.scores.push_back(static_cast<float>(*rec.scene->score / 100.0));
    if (mirror) {
      d.scenes.push_back(mirrorLeftRight(*rec.scene));
      d.scores.push_back(d.scores.back());
    }
  }
  if (bad) std::cerr << path << ": " << bad << " lines without a valid rated scene skipped\n";
  return d;
}

training::Dataset bootstrapDataset(const std::string& dir, std::size_t limit) {
  training::Dataset d;
  auto samples = training::readBootstrapSet(dir);
  if (limit && samples.size() > limit) samples.resize(limit);
  d.maps.reserve(samples.size() * kMapCells);
  for (auto& s : samples) {
    d.scenes.push_back(std::move(s.scene));
    d.maps.insert(d.maps.end(), s.map.data(), s.map.data() + kMapCells);
  }
  return d;
}

double engineMse(const Engine& engine, const training::Dataset& d) {
  double sum = 0.0;
  MapF map;
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (d.isMap()) {
      engine.infer(d.scenes[i], map);
      Eigen::Map<const Eigen::ArrayXf> t(d.maps.data() + i * kMapCells, kMapCells);
      Eigen::Map<const Eigen::ArrayXf> y(map.data(), kMapCells);
      sum += (y - t).square().cast<double>().mean();
    } else {
      const double e = engine.score(d.scenes[i]) - d.scores[i];
      sum += e * e;
    }
  }
  return sum / static_cast<double>(d.size());
}

int runTrain(const TrainArgs& a, bool two_d) {
  const char* name = two_d ? "train-2d" : "train-1d";
  try {
    training::Dataset train =
        two_d ? bootstrapDataset(a.train, a.limit) : socnavDataset(a.train, !a.no_mirror, a.limit);
    training::Dataset dev = two_d ? bootstrapDataset(a.dev, 0) : socnavDataset(a.dev, false, 0);
    std::cerr << name << ": " << train.size() << " training samples, " << dev.size()
              << " dev samples\n";
    Model init;
    if (!a.init.empty()) {
      init = loadModel(a.init);
    } else {
      ArchitectureOptions arch;
      arch.kind = two_d ? ModelKind::Map2D : ModelKind::Score1D;
      arch.hidden_widths = a.hidden_widths;
      arch.gnn_out_channels = a.out_channels;
      arch.num_bases = a.bases;
      arch.deconv1_channels = a.deconv_channels;
      arch.hidden_activation = activationFromString(a.activation);
      arch.gnn_output_activation = arch.hidden_activation;
      init = initRandomModel(arch, a.seed);
    }
    if (init.header.kind != (two_d ? ModelKind::Map2D : ModelKind::Score1D))
      throw ConfigError("--init is not a " + std::string(two_d ? "2d" : "1d") + " model");
    init.header.name = two_d ? "sngnn2d" : "sngnn1d";
    init.header.version = std::string(name) + "-seed-" + std::to_string(a.seed);
    init.header.metadata["trained_on"] = a.train;
    init.header.metadata["note"] = "";
    training::TrainerOptions opt;
    opt.threads = a.threads;
    opt.seed = a.seed;
    opt.adam.weight_decay = a.weight_decay;
    opt.max_grad_norm = 5.0;
    const std::uint64_t per_epoch = (train.size() + a.batch - 1) / a.batch;
    opt.schedule.kind = training::LrSchedule::Kind::Cosine;
    opt.schedule.base_lr = a.lr;
    opt.schedule.min_lr = std::min(a.min_lr, a.lr);
    opt.schedule.warmup_steps = std::min<std::uint64_t>(per_epoch, 500);
    opt.schedule.total_steps = per_epoch * a.epochs + 1;
    training::Trainer trainer(init, opt);
    const GraphBuilder builder(graphGeometryOf(init.header));  // kind checked above
    training::FitOptions fo;
    fo.epochs = a.epochs;
    fo.batch_size = a.batch;
    fo.patience = a.patience;
    fo.max_seconds = a.max_minutes * 60.0;
    fo.out_dir = a.out;
    fo.name = name;
    const training::FitResult r = training::fit(trainer, builder, train, dev, fo);
    // Final figures with the deployed path (the engine) on the best model.
    Model best = loadModel(std::filesystem::path(a.out) / "best.model");
    const Engine engine(best);
    const training::Dataset train_plain =
        two_d ? training::Dataset{} : socnavDataset(a.train, false, a.limit);
    nlohmann::json out = {{"command", name},
                          {"epochs_run", r.epochs_run},
                          {"best_epoch", r.best_epoch},
                          {"early_stopped", r.early_stopped},
                          {"out_of_time", r.out_of_time},
                          {"seconds", r.seconds},
                          {"train_mse", engineMse(engine, two_d ? train : train_plain)},
                          {"dev_mse", engineMse(engine, dev)},
                          {"model", (std::filesystem::path(a.out) / "best.model").string()}};
    std::cout << out.dump(2) << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "sngnn2d " << name << ": " << e.what() << "\n";
    return 1;
  }
}

void addCommon(CLI::App* cmd, TrainArgs& a) {
  cmd->add_option("--out", a.out, "Run folder: best.model, last.ckpt, log.jsonl")->required();
  cmd->add_option("--init", a.init, "Start from this model instead of random weights");
  cmd->add_option("--epochs", a.epochs, "Maximum epochs");
  cmd->add_option("--batch", a.batch, "Mini-batch size");
  cmd->add_option("--lr", a.lr, "Peak learning rate (cosine schedule with warm-up)");
  cmd->add_option("--min-lr", a.min_lr, "Final learning rate");
  cmd->add_option("--weight-decay", a.weight_decay, "Decoupled weight decay (AdamW)");
  cmd->add_option("--seed", a.seed, "Seed of the initial weights and the shuffling");
  cmd->add_option("--threads", a.threads, "Threads (default: all cores)");
  cmd->add_option("--hidden-widths", a.hidden_widths, "Hidden R-GCN widths")->delimiter(',');
  cmd->add_option("--out-channels", a.out_channels, "Channels of the last R-GCN layer (2d)");
  cmd->add_option("--bases", a.bases, "Basis matrices per R-GCN layer");
  cmd->add_option("--deconv-channels", a.deconv_channels, "First deconvolution's channels (2d)");
  cmd->add_option("--activation", a.activation, "Hidden activation")
      ->check(CLI::IsMember({"elu", "leaky_relu", "relu", "tanh"}));
  cmd->add_option("--patience", a.patience, "Epochs without dev improvement before stopping");
  cmd->add_option("--max-minutes", a.max_minutes, "Stop after the epoch that passes this time");
  cmd->add_option("--limit", a.limit, "Use only the first N training scenes (smoke runs)");
}

}  // namespace

void registerTrain(CLI::App& app, int& exit_code) {
  auto a1 = std::make_shared<TrainArgs>();
  CLI::App* c1 = app.add_subcommand("train-1d", "Train SNGNN-1D on SocNav1 ratings");
  c1->add_option("--train", a1->train, "SocNav1 training JSON lines")->required();
  c1->add_option("--dev", a1->dev, "SocNav1 dev JSON lines")->required();
  c1->add_flag("--no-mirror", a1->no_mirror, "Do not add the left-right mirrored scenes");
  addCommon(c1, *a1);
  c1->callback([a1, &exit_code] { exit_code = runTrain(*a1, false); });

  auto a2 = std::make_shared<TrainArgs>();
  a2->epochs = 30;
  CLI::App* c2 = app.add_subcommand("train-2d", "Train SNGNN-2D on a bootstrapped map set");
  c2->add_option("--train", a2->train, "Bootstrap folder (training)")->required();
  c2->add_option("--dev", a2->dev, "Bootstrap folder (dev)")->required();
  addCommon(c2, *a2);
  c2->callback([a2, &exit_code] { exit_code = runTrain(*a2, true); });
}

}  // namespace sngnn2d::cli
