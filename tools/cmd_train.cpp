// `sngnn2d train-1d` and `sngnn2d train-2d`: the two trainers (training::runTraining,
// training/fit.hpp).
//
//   sngnn2d train-1d --train FILE.jsonl --dev FILE.jsonl --out DIR [options]
//       SNGNN-1D on SocNav1 ratings: target score / 100, the dataset's mirror augmentation
//       (left-right) on the training set, early stopping on the dev set.
//   sngnn2d train-2d --train DIR --dev DIR --out DIR [options]
//       SNGNN-2D on bootstrapped maps (folders written by `sngnn2d bootstrap`); --mirror adds
//       each training sample's left-right mirror (scene with velocities, and map).
//   --graph-schema static|dynamic|paper: the graph of the model trained (docs/conventions.md);
//       dynamic adds each human's vx, vy. A static --init model is widened to dynamic with zero
//       weights for the new inputs, so training starts from its maps. paper (3) is the authors'
//       graph (30 relations): random weights of the same architecture options, or a paper --init
//       (a static or dynamic --init is refused, exit status 3).
//
// Both write DIR/best.model, DIR/last.ckpt (resume by running the same command again),
// DIR/log.jsonl (one line per epoch) and print a JSON summary on stdout.
// Exit status (base/exit_codes.hpp): 0 done; 1 done, but some SocNav1 lines were left out (no
// score, or the scene does not parse or validate); 2 unusable options or data (or an unusable
// last.ckpt in DIR); 3 the --init model does not load or is of the other kind; 4 a failure
// while training (writing the run's files).
#include <CLI/CLI.hpp>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "sngnn2d/base/exit_codes.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/training/checkpoint.hpp"
#include "sngnn2d/training/fit.hpp"

namespace sngnn2d::cli {
namespace {

struct TrainArgs {
  training::TrainJob job;
  std::vector<int> hidden_widths = ArchitectureOptions{}.hidden_widths;
  std::string activation = "elu";
  bool no_mirror = false;
  bool mirror_maps = false;
  std::string graph_schema = "static";
};

int runTrain(TrainArgs a, ModelKind kind) {
  training::TrainJob& job = a.job;
  job.kind = kind;
  job.mirror = !a.no_mirror;
  job.mirror_maps = a.mirror_maps;
  job.schema = graphSchemaFromString(a.graph_schema);  // checked by CLI11
  job.arch.hidden_widths = a.hidden_widths;
  job.arch.hidden_activation = activationFromString(a.activation);  // checked by CLI11
  job.arch.gnn_output_activation = job.arch.hidden_activation;
  const std::string prefix = "sngnn2d " + job.name() + ": ";
  training::TrainData data;
  try {
    data = training::loadTrainData(job);
  } catch (const std::exception& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitUsage;
  }
  for (const std::string& line : data.skipped_lines) std::cerr << line << ": skipped\n";
  std::cerr << job.name() << ": " << data.train.size() << " training samples, " << data.dev.size()
            << " dev samples\n";
  Model init;
  try {
    init = training::initialModel(job);
  } catch (const std::exception& e) {
    std::cerr << prefix << e.what() << "\n";
    return job.init.empty() ? kExitUsage : kExitModelError;  // random init: the options
  }
  training::TrainSummary s;
  try {
    s = training::runTraining(job, data, init);
  } catch (const std::invalid_argument& e) {  // ConfigError: options that do not fit the data
    std::cerr << prefix << e.what() << "\n";
    return kExitUsage;
  } catch (const training::CheckpointError& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitUsage;
  } catch (const std::exception& e) {
    std::cerr << prefix << e.what() << "\n";
    return kExitRuntimeError;
  }
  const nlohmann::json out = {{"command", job.name()},
                              {"epochs_run", s.fit.epochs_run},
                              {"best_epoch", s.fit.best_epoch},
                              {"early_stopped", s.fit.early_stopped},
                              {"out_of_time", s.fit.out_of_time},
                              {"seconds", s.fit.seconds},
                              {"train_mse", s.train_mse},
                              {"dev_mse", s.dev_mse},
                              {"model", s.model.string()}};
  std::cout << out.dump(2) << "\n";
  return data.skipped_lines.empty() ? kExitOk : kExitSomeFailed;
}

void addCommon(CLI::App* cmd, TrainArgs& a) {
  training::TrainJob& j = a.job;
  cmd->add_option("--out", j.out_dir, "Run folder: best.model, last.ckpt, log.jsonl")->required();
  cmd->add_option("--init", j.init, "Start from this model instead of random weights");
  cmd->add_option("--epochs", j.epochs, "Maximum epochs");
  cmd->add_option("--batch", j.batch, "Mini-batch size");
  cmd->add_option("--lr", j.lr, "Peak learning rate (cosine schedule with warm-up)");
  cmd->add_option("--min-lr", j.min_lr, "Final learning rate");
  cmd->add_option("--weight-decay", j.weight_decay, "Decoupled weight decay (AdamW)");
  cmd->add_option("--seed", j.seed, "Seed of the initial weights and the shuffling");
  cmd->add_option("--threads", j.threads, "Threads (default 0: all cores)");
  cmd->add_option("--hidden-widths", a.hidden_widths, "Hidden R-GCN widths")->delimiter(',');
  cmd->add_option("--out-channels", j.arch.gnn_out_channels,
                  "Channels of the last R-GCN layer (2d)");
  cmd->add_option("--bases", j.arch.num_bases, "Basis matrices per R-GCN layer");
  cmd->add_option("--deconv-channels", j.arch.deconv1_channels,
                  "First deconvolution's channels (2d)");
  cmd->add_option("--activation", a.activation, "Hidden activation")
      ->check(CLI::IsMember({"elu", "leaky_relu", "relu", "tanh"}));
  cmd->add_option("--patience", j.patience, "Epochs without dev improvement before stopping");
  cmd->add_option("--max-minutes", j.max_minutes, "Stop after the epoch that passes this time");
  cmd->add_option("--limit", j.limit, "Use only the first N training scenes (smoke runs)");
  cmd->add_option("--graph-schema", a.graph_schema,
                  "Graph of the model: static (21 features), dynamic (23: human vx, vy too) or "
                  "paper (the authors' graph, 30 relations); a static --init model is widened to "
                  "dynamic with zero weights for the new inputs; a paper run starts from random "
                  "weights or a paper --init")
      ->check(CLI::IsMember({"static", "dynamic", "paper", "1", "2", "3"}));
}

constexpr const char* kExitHelp =
    " Exit status: 0 done, 1 done but some SocNav1 lines skipped, 2 unusable options or data, 3 "
    "unusable --init model, 4 failure while training";

}  // namespace

void registerTrain(CLI::App& app, int& exit_code) {
  auto a1 = std::make_shared<TrainArgs>();
  CLI::App* c1 =
      app.add_subcommand("train-1d", std::string("Train SNGNN-1D on SocNav1 ratings.") + kExitHelp);
  c1->add_option("--train", a1->job.train, "SocNav1 training JSON lines")->required();
  c1->add_option("--dev", a1->job.dev, "SocNav1 dev JSON lines")->required();
  c1->add_flag("--no-mirror", a1->no_mirror, "Do not add the left-right mirrored scenes");
  addCommon(c1, *a1);
  c1->callback([a1, &exit_code] { exit_code = runTrain(*a1, ModelKind::Score1D); });

  auto a2 = std::make_shared<TrainArgs>();
  a2->job.epochs = 30;
  CLI::App* c2 = app.add_subcommand(
      "train-2d", std::string("Train SNGNN-2D on a bootstrapped map set.") + kExitHelp);
  c2->add_option("--train", a2->job.train, "Bootstrap folder (training)")->required();
  c2->add_option("--extra-train", a2->job.extra_train,
                 "More bootstrap folders appended to --train (repeatable)");
  c2->add_option("--dev", a2->job.dev, "Bootstrap folder (dev)")->required();
  c2->add_flag("--mirror", a2->mirror_maps,
               "Add each training sample's left-right mirror (scene, velocities and map)");
  addCommon(c2, *a2);
  c2->callback([a2, &exit_code] { exit_code = runTrain(*a2, ModelKind::Map2D); });
}

}  // namespace sngnn2d::cli
