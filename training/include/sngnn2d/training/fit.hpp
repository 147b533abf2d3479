// The epoch loop shared by the SNGNN-1D and SNGNN-2D trainers: shuffled mini-batches, progress
// on stderr, evaluation on the dev set after every epoch, early stopping, a checkpoint every
// epoch (resumable), the best model so far, and a JSON-lines log of every epoch. On top of it,
// the whole recipe of `sngnn2d train-1d` / `train-2d` (TrainJob, runTraining): data from files,
// the initial model, the schedule, fit(), and the final figures with the engine (eval.hpp).
//
// Files in FitOptions::out_dir:
//   last.ckpt     the trainer's state after the last finished epoch (resume point)
//   best.model    the model with the lowest dev loss so far (header trained = true)
//   log.jsonl     one JSON object per epoch: epoch, train_loss, dev_loss, best_dev_loss, lr,
//                 seconds, samples_per_s, step
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sngnn2d/graph.hpp"
#include "sngnn2d/model.hpp"
#include "sngnn2d/scene.hpp"
#include "sngnn2d/training/trainer.hpp"

namespace sngnn2d::training {

/// Scenes with targets: a score per scene (1d) or a map per scene (2d, kMapCells floats each,
/// engine cell order, acceptability).
struct Dataset {
  std::vector<Scene> scenes;
  std::vector<float> scores;  ///< 1d targets in [0, 1], one per scene
  std::vector<float> maps;    ///< 2d targets, kMapCells per scene
  bool isMap() const { return !maps.empty(); }
  std::size_t size() const { return scenes.size(); }
};

struct FitOptions {
  int epochs = 30;
  int batch_size = 32;
  int patience = 6;          ///< stop after this many epochs without a better dev loss
  double min_delta = 0.0;    ///< an improvement must exceed this
  double max_seconds = 0.0;  ///< stop after the epoch that passes this wall time (0: none)
  std::filesystem::path out_dir;
  bool resume = true;        ///< continue from out_dir/last.ckpt when it exists
  std::string name = "fit";  ///< prefix of progress lines
  /// @throws ConfigError naming the field.
  void validate() const;
};

struct FitResult {
  int epochs_run = 0;  ///< epochs finished in total (resumed ones included)
  int best_epoch = 0;  ///< 1-based epoch of the best dev loss
  double best_dev_loss = 0.0;
  double last_train_loss = 0.0;
  double seconds = 0.0;  ///< wall time of this call
  bool early_stopped = false;
  bool out_of_time = false;
};

/// Trains until `epochs`, early stopping or the time budget. The trainer's schedule should
/// cover epochs * ceil(train.size() / batch_size) steps.
/// @throws ConfigError for empty or mismatched data; CheckpointError for an unusable checkpoint.
FitResult fit(Trainer& trainer, const GraphBuilder& builder, const Dataset& train,
              const Dataset& dev, const FitOptions& options);

/// Mean loss of the trainer's current model over a dataset (graphs built in chunks).
double evaluateDataset(Trainer& trainer, const GraphBuilder& builder, const Dataset& data);

// ---- The trainers' recipe (`sngnn2d train-1d`, `sngnn2d train-2d`) --------------------------

/// What a training run is: data, initial model, optimiser settings.
struct TrainJob {
  ModelKind kind = ModelKind::Score1D;  ///< Score1D: SNGNN-1D; Map2D: SNGNN-2D
  std::filesystem::path train;  ///< 1d: SocNav1 JSON lines with scores; 2d: a bootstrap folder
  /// 2d only: more bootstrap folders whose samples are appended to train's (for example the
  /// dynamic set plus the simulator snapshots of docs/dynamics.md); `limit` applies to train only.
  std::vector<std::filesystem::path> extra_train;
  std::filesystem::path dev;      ///< the same kind of data, for early stopping
  std::filesystem::path out_dir;  ///< best.model, last.ckpt, log.jsonl (see fit())
  std::filesystem::path init;     ///< start from this model; empty: random weights (arch, seed)
  ArchitectureOptions arch;       ///< of the random initial model (arch.kind is set from kind)
  int epochs = 40;
  int batch = 32;              ///< mini-batch size
  double lr = 1e-3;            ///< peak learning rate: linear warm-up (one epoch, at most 500
                               ///< steps), then cosine down to min_lr
  double min_lr = 1e-5;        ///< final learning rate (at most lr)
  double weight_decay = 0.0;   ///< decoupled weight decay (AdamW)
  double max_grad_norm = 5.0;  ///< gradient clipping (0: none)
  std::uint64_t seed = 1;      ///< initial weights and the shuffling
  int threads = 0;             ///< 0: all cores (at most 256)
  int patience = 6;            ///< epochs without a better dev loss before stopping
  double max_minutes = 0.0;    ///< stop after the epoch that passes this time (0: none)
  bool mirror = true;          ///< 1d: add the left-right mirrored scenes to the training set
  bool mirror_maps = false;    ///< 2d: add each training sample's mirror (scene and map)
  /// Node features of the model trained (its input width): a random initial model gets this
  /// schema; a static `init` model is widened to a dynamic one (widenToSchema). Paper (3): the
  /// authors' graph; `init` must then be a paper model (no other schema converts to it).
  GraphSchema schema = GraphSchema::Static;
  std::size_t limit = 0;  ///< use only the first N training scenes (0: all)

  /// "train-1d" or "train-2d": the progress prefix and the model version's stem.
  std::string name() const;
  /// @throws ConfigError naming the field (epochs, batch, patience >= 1; lr > 0; min_lr,
  ///         weight_decay, max_grad_norm, max_minutes >= 0; threads in [0, 256]; out_dir set;
  ///         extra_train only for a 2d job).
  void validate() const;
};

/// The data of a run, read from the job's files.
struct TrainData {
  Dataset train;  ///< 1d: mirrored unless job.mirror is false
  Dataset dev;
  /// 1d: the SocNav1 lines left out, "<file>:<line>: <why>" (eval.hpp socnavDataset).
  std::vector<std::string> skipped_lines;
};

/// Reads job.train and job.dev (socnavDataset for 1d, bootstrapDataset for 2d).
/// @throws ConfigError for an invalid job or an empty set; std::runtime_error (BootstrapError,
///         FileError, ...) when a file cannot be read.
TrainData loadTrainData(const TrainJob& job);

/// The model training starts from: job.init (widened to job.schema when it is a static model
/// and job.schema is dynamic), or random weights of job.arch, job.schema and job.seed; its
/// header named "sngnn1d"/"sngnn2d", version "<name()>-seed-<seed>", metadata trained_on.
/// @throws ModelFileError when job.init does not load; ConfigError when it is of another kind,
///         of a schema that cannot become job.schema, or job.arch is unusable.
Model initialModel(const TrainJob& job);

/// `model` reading the node features of `schema`: the same model when it already does; a static
/// model made dynamic by zero input weights (gnn.0.basis and gnn.0.self rows) for the velocity
/// features, so that it computes bit for bit the static model's maps whatever the velocities
/// until training changes those weights.
/// @throws ConfigError for any other change of schema (dynamic to static drops inputs; to or
///         from the paper schema, another graph, the message names both schemas).
Model widenToSchema(const Model& model, GraphSchema schema);

/// What runTraining() did.
struct TrainSummary {
  FitResult fit;
  double train_mse = 0.0;       ///< engineMse of best.model on the training set (1d: unmirrored)
  double dev_mse = 0.0;         ///< engineMse of best.model on the dev set
  std::filesystem::path model;  ///< out_dir / "best.model"
};

/// Trains `initial` on `data` as the job says (fit(): resumes from out_dir/last.ckpt when it is
/// there), then computes the final figures with the engine on best.model. `data` is as
/// loadTrainData(job) makes it (with job.mirror, each 1d training scene followed by its mirror).
/// @throws ConfigError for an invalid job or data that do not fit the model; CheckpointError for
///         an unusable last.ckpt; ModelFileError / FileError when writing the run's files fails.
TrainSummary runTraining(const TrainJob& job, const TrainData& data, const Model& initial);

}  // namespace sngnn2d::training
