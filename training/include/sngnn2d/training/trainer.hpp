// The Trainer: one data-parallel optimiser step over a mini-batch of graphs (a Network, Adam,
// the learning-rate schedule and per-thread workspaces). The SNGNN-1D and SNGNN-2D trainers
// (data, epochs, validation, metrics: fit.hpp) are built on it.
//
//   sngnn2d::training::TrainerOptions opt;
//   opt.schedule = {.kind = LrSchedule::Kind::Cosine, .base_lr = 1e-3, .total_steps = 10000};
//   opt.threads = 2;
//   sngnn2d::training::Trainer trainer(sngnn2d::initRandomModel(arch, seed), opt);
//   for (...) {
//     std::vector<Sample> batch = ...;                 // graphs from the model's GraphBuilder
//     const StepStats s = trainer.step(batch);         // mean loss before the update
//   }
//   trainer.saveCheckpoint("run.ckpt");                // resume later with loadCheckpoint()
//   sngnn2d::saveModel(trainer.model(), "run.model");
//
// ## Determinism
// A batch is cut into consecutive groups of TrainerOptions::samples_per_slot samples; each group
// accumulates its samples' gradients, in order, into its own gradient slot (whichever thread
// runs it), and the slots are summed in group order (in parallel over disjoint parameter
// ranges). The grouping does not depend on the thread count, so a step's result depends neither
// on which thread ran which group nor on the number of threads: runs are bitwise identical for
// the same seed, data order and options, for ANY thread count (tested for 1, 2 and 3 threads).
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "sngnn2d/model.hpp"
#include "sngnn2d/training/adam.hpp"
#include "sngnn2d/training/checkpoint.hpp"
#include "sngnn2d/training/network.hpp"

namespace sngnn2d::training {

/// What a Trainer does besides the data.
struct TrainerOptions {
  AdamOptions adam;
  LrSchedule schedule;
  /// Threads computing the samples of a batch (1: the calling thread only).
  int threads = 1;
  /// Consecutive samples accumulated into one gradient buffer (see "Determinism" above). Larger
  /// values save memory and summing time; at most ceil(batch / samples_per_slot) threads work.
  /// Results depend on this value (float rounding), not on `threads`.
  int samples_per_slot = 4;
  /// Clip the batch gradient to this L2 norm (0: no clipping).
  double max_grad_norm = 0.0;
  /// Apply weight decay to biases too (default: weights only).
  bool decay_biases = false;
  /// Seed of the trainer's RNG (rng(): for the caller's shuffling and sampling).
  std::uint64_t seed = 0;
  /// How the R-GCN layers compute the grid lattice (see LatticePath).
  LatticePath lattice_path = LatticePath::Im2col;
  /// @throws ConfigError naming the field (threads in [1, 256], samples_per_slot in [1, 4096],
  ///         max_grad_norm >= 0, and the Adam options and schedule).
  void validate() const;
};

/// What one step did.
struct StepStats {
  double loss = 0.0;       ///< mean loss over the batch, before the update
  double grad_norm = 0.0;  ///< L2 norm of the mean gradient, before clipping
  double lr = 0.0;         ///< learning rate used
  std::uint64_t step = 0;  ///< updates done after this one
  bool clipped = false;    ///< the gradient was scaled down to max_grad_norm
};

/// A network, Adam, the schedule and per-thread workspaces: one call per mini-batch.
/// Not thread-safe itself (it uses its own threads). Memory: one expanded gradient per slot
/// (layout().numExpanded() floats, 423 KB for the default 2D model; a batch of 32 has 8 slots),
/// plus one Workspace per thread.
class Trainer {
 public:
  /// @throws ConfigError for invalid options or a model that does not check().
  Trainer(const Model& initial, TrainerOptions options);
  ~Trainer();
  /// Not copyable (it owns workspaces and a large gradient buffer).
  Trainer(const Trainer&) = delete;
  Trainer& operator=(const Trainer&) = delete;

  /// One optimiser step on the mean loss of `batch`: gradient (accumulated over the batch,
  /// data-parallel), optional clipping, Adam at schedule.at(stepCount()), step + 1.
  /// @throws ConfigError for an empty batch or a sample that does not fit the model (nothing
  ///         is changed then).
  StepStats step(std::span<const Sample> batch);
  /// The mean loss of `batch` and its gradient in model-file form (numParameters() values,
  /// mean over the batch), without updating anything. @throws as step().
  double computeGradient(std::span<const Sample> batch, std::vector<float>& grad);
  /// The mean loss over `samples` (forward only, data-parallel); per-sample losses in
  /// `per_sample` when not null. @throws ConfigError as step() (an empty span gives 0).
  double evaluate(std::span<const Sample> samples, std::vector<double>* per_sample = nullptr);

  /// The current parameters as a model (header as given, or as set by setHeader()).
  Model model() const { return network_.toModel(); }
  /// The network being trained (parameters, layout, forward for inspection).
  const Network<float>& network() const { return network_; }
  /// Replaces the descriptive header fields (name, version, trained, metadata) of model().
  /// @throws ConfigError for another architecture.
  void setHeader(const ModelHeader& header) { network_.setHeader(header); }
  /// The options given to the constructor (validated).
  const TrainerOptions& options() const { return options_; }
  /// Updates done so far.
  std::uint64_t stepCount() const { return adam_.step(); }
  /// The trainer's RNG (seeded with options.seed; saved in checkpoints).
  std::mt19937_64& rng() { return rng_; }

  /// The state to checkpoint, with `metadata` attached.
  TrainingState state(std::map<std::string, std::string> metadata = {}) const;
  /// Resumes from a state. @throws CheckpointError when its architecture differs from this
  /// trainer's, its moments do not fit, or its RNG state does not parse.
  void restore(const TrainingState& state);
  /// state() to a file (saveCheckpoint). @throws as saveCheckpoint.
  void saveCheckpoint(const std::filesystem::path& path,
                      std::map<std::string, std::string> metadata = {}) const;
  /// loadCheckpoint() then restore(); returns the checkpoint's metadata.
  std::map<std::string, std::string> loadCheckpoint(const std::filesystem::path& path);

 private:
  struct Workers;
  // Fills loss_ per sample and, when with_gradient, the batch-summed expanded gradient.
  void run(std::span<const Sample> batch, bool with_gradient);

  TrainerOptions options_;
  Network<float> network_;
  Adam adam_;
  std::vector<std::uint8_t> decay_mask_;
  std::mt19937_64 rng_;
  std::unique_ptr<Workers> workers_;
  std::vector<double> losses_;
  Buffer<float> slots_;     // expanded gradients, one per group of samples_per_slot samples
  Buffer<float> expanded_;  // their sum
  std::vector<float> grad_;
};

}  // namespace sngnn2d::training
