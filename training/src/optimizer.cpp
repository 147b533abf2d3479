// Adam (and AdamW) and the learning-rate schedules (adam.hpp). Checkpoints are in
// checkpoint.cpp, the Trainer in trainer.cpp.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/training/adam.hpp"

namespace sngnn2d::training {

// ---- Adam -----------------------------------------------------------------------------------

void AdamOptions::validate() const {
  constexpr const char* kWhere = "AdamOptions";
  check::that(std::isfinite(beta1) && beta1 >= 0.0 && beta1 < 1.0, kWhere, "beta1", beta1,
              "must be in [0, 1)");
  check::that(std::isfinite(beta2) && beta2 >= 0.0 && beta2 < 1.0, kWhere, "beta2", beta2,
              "must be in [0, 1)");
  check::positive(eps, kWhere, "eps");
  check::nonNegative(weight_decay, kWhere, "weight_decay");
}

Adam::Adam(std::size_t num_parameters, AdamOptions options)
    : options_(options), m_(num_parameters, 0.0f), v_(num_parameters, 0.0f) {
  options_.validate();
}

void Adam::update(std::span<float> params, std::span<const float> grad, double lr,
                  std::span<const std::uint8_t> decay_mask) {
  const std::size_t n = m_.size();
  if (params.size() != n || grad.size() != n || (!decay_mask.empty() && decay_mask.size() != n)) {
    throw std::invalid_argument("Adam::update: expected " + std::to_string(n) +
                                " parameters, gradients and mask entries; got " +
                                std::to_string(params.size()) + ", " + std::to_string(grad.size()) +
                                ", " + std::to_string(decay_mask.size()));
  }
  ++step_;
  const double t = static_cast<double>(step_);
  const double bc1 = 1.0 - std::pow(options_.beta1, t);
  const double bc2 = 1.0 - std::pow(options_.beta2, t);
  const float b1 = static_cast<float>(options_.beta1), b2 = static_cast<float>(options_.beta2);
  const float step_size = static_cast<float>(lr / bc1);
  const float inv_sqrt_bc2 = static_cast<float>(1.0 / std::sqrt(bc2));
  const float eps = static_cast<float>(options_.eps);
  const float wd = static_cast<float>(options_.weight_decay);
  const float lr_wd = static_cast<float>(lr * options_.weight_decay);
  const bool decay = options_.weight_decay > 0.0;
  const bool decoupled = options_.decoupled_weight_decay;
  for (std::size_t i = 0; i < n; ++i) {
    float g = grad[i];
    float p = params[i];
    if (decay && (decay_mask.empty() || decay_mask[i] != 0)) {
      if (decoupled) {
        p -= lr_wd * p;
      } else {
        g += wd * p;
      }
    }
    m_[i] = b1 * m_[i] + (1.0f - b1) * g;
    v_[i] = b2 * v_[i] + (1.0f - b2) * g * g;
    p -= step_size * m_[i] / (std::sqrt(v_[i]) * inv_sqrt_bc2 + eps);
    params[i] = p;
  }
}

void Adam::setState(std::uint64_t step, std::vector<float> m, std::vector<float> v) {
  if (m.size() != m_.size() || v.size() != v_.size()) {
    throw std::invalid_argument("Adam::setState: expected " + std::to_string(m_.size()) +
                                " moments, got " + std::to_string(m.size()) + " and " +
                                std::to_string(v.size()));
  }
  step_ = step;
  m_ = std::move(m);
  v_ = std::move(v);
}

// ---- Learning-rate schedule -----------------------------------------------------------------

double LrSchedule::at(std::uint64_t step) const {
  if (step < warmup_steps) {
    return base_lr * static_cast<double>(step + 1) / static_cast<double>(warmup_steps);
  }
  const std::uint64_t s = step - warmup_steps;
  switch (kind) {
    case Kind::Constant:
      return base_lr;
    case Kind::Step:
      return base_lr *
             std::pow(gamma, static_cast<double>(s / std::max<std::uint64_t>(1, step_size)));
    case Kind::Cosine: {
      const double span =
          static_cast<double>(total_steps > warmup_steps ? total_steps - warmup_steps : 1);
      const double p = std::min(1.0, static_cast<double>(s) / span);
      return min_lr + (base_lr - min_lr) * 0.5 * (1.0 + std::cos(std::numbers::pi * p));
    }
  }
  return base_lr;
}

void LrSchedule::validate() const {
  constexpr const char* kWhere = "LrSchedule";
  check::positive(base_lr, kWhere, "base_lr");
  if (kind == Kind::Step) {
    check::that(step_size >= 1, kWhere, "step_size", static_cast<double>(step_size),
                "must be >= 1");
    check::that(std::isfinite(gamma) && gamma > 0.0 && gamma <= 1.0, kWhere, "gamma", gamma,
                "must be in (0, 1]");
  }
  if (kind == Kind::Cosine) {
    check::that(total_steps > warmup_steps, kWhere, "total_steps", static_cast<double>(total_steps),
                "must be > warmup_steps (" + std::to_string(warmup_steps) + ") for cosine");
    check::inRange(min_lr, 0.0, base_lr, kWhere, "min_lr");
  }
}

std::string toString(LrSchedule::Kind kind) {
  switch (kind) {
    case LrSchedule::Kind::Constant:
      return "constant";
    case LrSchedule::Kind::Step:
      return "step";
    case LrSchedule::Kind::Cosine:
      return "cosine";
  }
  return "constant";
}

LrSchedule::Kind lrScheduleKindFromString(const std::string& name) {
  for (auto k : {LrSchedule::Kind::Constant, LrSchedule::Kind::Step, LrSchedule::Kind::Cosine}) {
    if (toString(k) == name) return k;
  }
  throw ConfigError("lrScheduleKindFromString: schedule '" + name +
                    "' is not one of constant, step, cosine");
}

}  // namespace sngnn2d::training
