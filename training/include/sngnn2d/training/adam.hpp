// Adam (and AdamW) on a flat parameter vector, and the learning-rate schedules the trainers use.
// The Trainer that applies them to a network is in trainer.hpp; optimizer.hpp includes both.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace sngnn2d::training {

// ---- Adam -----------------------------------------------------------------------------------

/// Adam's hyper-parameters (Kingma and Ba 2015; defaults as PyTorch).
struct AdamOptions {
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;
  /// Weight decay factor (0: none).
  double weight_decay = 0.0;
  /// true: decoupled decay as AdamW (p -= lr * weight_decay * p before the Adam step);
  /// false: L2 added to the gradient (g += weight_decay * p) as torch.optim.Adam.
  bool decoupled_weight_decay = true;
  /// @throws ConfigError naming the field: betas in [0, 1), eps > 0, weight_decay >= 0, finite.
  void validate() const;
};

/// Adam on a flat float vector, PyTorch's update rule:
///   m = b1 m + (1 - b1) g;  v = b2 v + (1 - b2) g^2;  t = t + 1
///   p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
class Adam {
 public:
  /// @throws ConfigError for invalid options.
  explicit Adam(std::size_t num_parameters, AdamOptions options = {});

  /// One update of `params` with gradient `grad` (both num_parameters values) at learning rate
  /// `lr`. `decay_mask`, when not empty, has one entry per parameter: weight decay applies where
  /// it is non-zero. @throws std::invalid_argument for mismatched sizes.
  void update(std::span<float> params, std::span<const float> grad, double lr,
              std::span<const std::uint8_t> decay_mask = {});

  /// Updates done so far (t).
  std::uint64_t step() const { return step_; }
  /// m, one value per parameter.
  const std::vector<float>& firstMoment() const { return m_; }
  /// v, one value per parameter.
  const std::vector<float>& secondMoment() const { return v_; }
  /// The hyper-parameters given to the constructor.
  const AdamOptions& options() const { return options_; }
  /// Number of parameters.
  std::size_t size() const { return m_.size(); }
  /// Restores a saved state. @throws std::invalid_argument when the moment sizes differ.
  void setState(std::uint64_t step, std::vector<float> m, std::vector<float> v);

 private:
  AdamOptions options_;
  std::vector<float> m_, v_;
  std::uint64_t step_ = 0;
};

// ---- Learning-rate schedule -----------------------------------------------------------------

/// The learning rate as a function of the step (updates done so far, from 0). An optional linear
/// warm-up comes first: lr = base_lr * (step + 1) / warmup_steps for step < warmup_steps.
/// After it, with s = step - warmup_steps:
///   Constant  base_lr
///   Step      base_lr * gamma^floor(s / step_size)
///   Cosine    min_lr + (base_lr - min_lr) (1 + cos(pi * min(1, s / (total_steps - warmup)))) / 2
struct LrSchedule {
  enum class Kind { Constant, Step, Cosine };
  Kind kind = Kind::Constant;
  double base_lr = 1e-3;
  std::uint64_t warmup_steps = 0;
  std::uint64_t step_size = 1000;  ///< Step: steps between decays
  double gamma = 0.5;              ///< Step: decay factor
  std::uint64_t total_steps = 0;   ///< Cosine: length of the run, warm-up included
  double min_lr = 0.0;             ///< Cosine: final learning rate

  /// The learning rate for update number `step` (0-based).
  double at(std::uint64_t step) const;
  /// @throws ConfigError naming the field (base_lr > 0 finite, step_size >= 1, gamma in (0, 1],
  ///         total_steps > warmup_steps for Cosine, 0 <= min_lr <= base_lr).
  void validate() const;
};
/// "constant", "step" or "cosine".
std::string toString(LrSchedule::Kind kind);
/// @throws ConfigError for another name.
LrSchedule::Kind lrScheduleKindFromString(const std::string& name);

}  // namespace sngnn2d::training
