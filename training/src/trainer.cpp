// The data-parallel Trainer (trainer.hpp): gradients of a batch in fixed groups on base's
// parallelFor, Adam, checkpoints of its state.
#include "sngnn2d/training/trainer.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>

#include "sngnn2d/base/check.hpp"
#include "sngnn2d/base/parallel.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d::training {

void TrainerOptions::validate() const {
  constexpr const char* kWhere = "TrainerOptions";
  check::inRange(threads, 1, 256, kWhere, "threads");
  check::inRange(samples_per_slot, 1, 4096, kWhere, "samples_per_slot");
  check::nonNegative(max_grad_norm, kWhere, "max_grad_norm");
  adam.validate();
  schedule.validate();
}

struct Trainer::Workers {
  std::vector<Workspace<float>> workspaces;
};

namespace {
TrainerOptions validated(TrainerOptions options) {
  options.validate();
  return options;
}
}  // namespace

Trainer::Trainer(const Model& initial, TrainerOptions options)
    : options_(validated(std::move(options))),
      network_(initial),
      adam_(network_.numParameters(), options_.adam),
      rng_(options_.seed),
      workers_(std::make_unique<Workers>()) {
  network_.setLatticePath(options_.lattice_path);
  if (options_.adam.weight_decay > 0.0) {
    decay_mask_ = network_.layout().decayMask(options_.decay_biases);
  }
  workers_->workspaces.resize(static_cast<std::size_t>(options_.threads));
  grad_.resize(network_.numParameters());
}

Trainer::~Trainer() = default;

void Trainer::run(std::span<const Sample> batch, bool with_gradient) {
  const bool is2d = network_.header().kind == ModelKind::Map2D;
  for (std::size_t i = 0; i < batch.size(); ++i) {
    const std::string where = "Trainer: sample " + std::to_string(i);
    network_.checkSample(batch[i], where.c_str());
    if (is2d && !batch[i].target_map) throw ConfigError(where + ": a 2d sample needs target_map");
  }
  const std::size_t b = batch.size();
  const std::size_t slot = network_.layout().numExpanded();
  losses_.assign(b, 0.0);
  if (!with_gradient) {
    parallelFor(options_.threads, b, [&](int w, std::size_t i) {
      losses_[i] = network_.loss(batch[i], workers_->workspaces[static_cast<std::size_t>(w)]);
    });
    return;
  }
  // Group g accumulates samples [g * per, (g + 1) * per) in order into slot g.
  const std::size_t per = static_cast<std::size_t>(options_.samples_per_slot);
  const std::size_t groups = (b + per - 1) / per;
  if (slots_.size() < groups * slot) slots_.resize(groups * slot);
  parallelFor(options_.threads, groups, [&](int w, std::size_t group) {
    Workspace<float>& ws = workers_->workspaces[static_cast<std::size_t>(w)];
    float* g = slots_.data() + group * slot;
    std::fill(g, g + slot, 0.0f);
    for (std::size_t i = group * per; i < std::min(b, (group + 1) * per); ++i) {
      losses_[i] = network_.lossAndGradient(batch[i], ws, g);
    }
  });
  // Sum the slots in group order; chunks of parameters in parallel (the order per element is
  // the same whatever the thread count).
  expanded_.resize(slot);
  constexpr std::size_t kChunk = 4096;
  const std::size_t chunks = (slot + kChunk - 1) / kChunk;
  parallelFor(options_.threads, chunks, [&](int, std::size_t c) {
    const std::size_t lo = c * kChunk, hi = std::min(slot, lo + kChunk);
    float* dst = expanded_.data();
    std::copy(slots_.data() + lo, slots_.data() + hi, dst + lo);
    for (std::size_t s = 1; s < groups; ++s) {
      const float* src = slots_.data() + s * slot;
      for (std::size_t k = lo; k < hi; ++k) dst[k] += src[k];
    }
  });
}

double Trainer::computeGradient(std::span<const Sample> batch, std::vector<float>& grad) {
  if (batch.empty()) throw ConfigError("Trainer::computeGradient: the batch is empty");
  run(batch, true);
  const float scale = static_cast<float>(1.0 / static_cast<double>(batch.size()));
  for (float& v : expanded_) v *= scale;
  grad.resize(network_.numParameters());
  network_.projectGradient(expanded_.data(), grad.data());
  double loss = 0.0;
  for (double l : losses_) loss += l;
  return loss / static_cast<double>(batch.size());
}

StepStats Trainer::step(std::span<const Sample> batch) {
  if (batch.empty()) throw ConfigError("Trainer::step: the batch is empty");
  StepStats stats;
  stats.loss = computeGradient(batch, grad_);
  double sq = 0.0;
  for (float g : grad_) sq += static_cast<double>(g) * g;
  stats.grad_norm = std::sqrt(sq);
  if (options_.max_grad_norm > 0.0 && stats.grad_norm > options_.max_grad_norm) {
    const float c = static_cast<float>(options_.max_grad_norm / (stats.grad_norm + 1e-6));
    for (float& g : grad_) g *= c;
    stats.clipped = true;
  }
  stats.lr = options_.schedule.at(adam_.step());
  adam_.update(network_.parameters(), grad_, stats.lr, decay_mask_);
  network_.refresh();
  stats.step = adam_.step();
  return stats;
}

double Trainer::evaluate(std::span<const Sample> samples, std::vector<double>* per_sample) {
  if (samples.empty()) {
    if (per_sample) per_sample->clear();
    return 0.0;
  }
  run(samples, false);
  if (per_sample) *per_sample = losses_;
  double loss = 0.0;
  for (double l : losses_) loss += l;
  return loss / static_cast<double>(samples.size());
}

TrainingState Trainer::state(std::map<std::string, std::string> metadata) const {
  TrainingState s;
  s.model = network_.toModel();
  s.step = adam_.step();
  s.adam_m = adam_.firstMoment();
  s.adam_v = adam_.secondMoment();
  std::ostringstream os;
  os << rng_;
  s.rng_state = os.str();
  s.metadata = std::move(metadata);
  return s;
}

void Trainer::restore(const TrainingState& state) {
  std::mt19937_64 rng;
  {
    std::istringstream is(state.rng_state);
    is >> rng;
    if (is.fail()) throw CheckpointError("Trainer::restore: the RNG state does not parse");
  }
  const std::size_t n = network_.numParameters();
  if (state.adam_m.size() != n || state.adam_v.size() != n) {
    throw CheckpointError("Trainer::restore: the trainer has " + std::to_string(n) +
                          " parameters, the state's moments " +
                          std::to_string(state.adam_m.size()) + " and " +
                          std::to_string(state.adam_v.size()));
  }
  std::optional<Network<float>> loaded;
  try {
    loaded.emplace(state.model);
    loaded->setHeader(network_.header());  // throws unless the architecture is the same
  } catch (const ConfigError& e) {
    throw CheckpointError(std::string("Trainer::restore: the state's model does not fit: ") +
                          e.what());
  }
  network_.setHeader(state.model.header);
  network_.parameters() = loaded->parameters();
  network_.refresh();
  adam_.setState(state.step, state.adam_m, state.adam_v);
  rng_ = rng;
}

void Trainer::saveCheckpoint(const std::filesystem::path& path,
                             std::map<std::string, std::string> metadata) const {
  training::saveCheckpoint(state(std::move(metadata)), path);
}

std::map<std::string, std::string> Trainer::loadCheckpoint(const std::filesystem::path& path) {
  TrainingState s = training::loadCheckpoint(path);
  restore(s);
  return std::move(s.metadata);
}

}  // namespace sngnn2d::training
