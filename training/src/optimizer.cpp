// Adam, learning-rate schedules, checkpoints and the data-parallel Trainer (see optimizer.hpp).
#include "sngnn2d/training/optimizer.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <cstring>
#include <exception>
#include <fstream>
#include <iterator>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>
#include <thread>

#include "sngnn2d/errors.hpp"

namespace sngnn2d::training {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw ConfigError(message);
}
bool finite(double v) {
  return std::isfinite(v);
}

// Runs f(worker, task) for task in [0, tasks) on `threads` threads (the caller is worker 0).
// Tasks are handed out dynamically; the first exception (lowest task) is rethrown after all
// threads have joined.
template <typename F>
void parallelFor(int threads, std::size_t tasks, F&& f) {
  if (tasks == 0) return;
  threads = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(threads), tasks));
  if (threads <= 1) {
    for (std::size_t i = 0; i < tasks; ++i) f(0, i);
    return;
  }
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr error;
  std::size_t error_task = tasks;
  const auto worker = [&](int w) {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= tasks) return;
      try {
        f(w, i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (i < error_task) {
          error_task = i;
          error = std::current_exception();
        }
      }
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(threads - 1));
  for (int w = 1; w < threads; ++w) pool.emplace_back(worker, w);
  worker(0);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// ---- Little-endian byte I/O -----------------------------------------------------------------

constexpr char kCheckpointMagic[8] = {'S', 'N', 'G', 'N', 'N', 'C', 'K', 'P'};
constexpr std::uint32_t kMaxRngStateBytes = 1u << 16;
constexpr std::uint32_t kMaxMetadataEntries = 4096;
constexpr std::uint32_t kMaxMetadataBytes = 1u << 20;

struct Writer {
  std::vector<std::uint8_t> bytes;
  void u32(std::uint32_t v) {
    for (int k = 0; k < 4; ++k) bytes.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void u64(std::uint64_t v) {
    for (int k = 0; k < 8; ++k) bytes.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
  }
  void raw(const void* data, std::size_t n) {
    const auto* p = static_cast<const std::uint8_t*>(data);
    bytes.insert(bytes.end(), p, p + n);
  }
  void str(const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size()));
    raw(s.data(), s.size());
  }
  void floats(const std::vector<float>& v) {
    for (float f : v) u32(std::bit_cast<std::uint32_t>(f));
  }
};

struct Reader {
  const std::vector<std::uint8_t>& bytes;
  std::size_t pos = 0;
  std::size_t end = 0;  // exclusive; the CRC is not part of the payload

  void need(std::size_t n, const char* what) const {
    if (end - pos < n) {
      throw CheckpointError("loadCheckpoint: truncated: " + std::string(what) + " at offset " +
                            std::to_string(pos) + " needs " + std::to_string(n) + " bytes, only " +
                            std::to_string(end - pos) + " left");
    }
  }
  std::uint32_t u32(const char* what) {
    need(4, what);
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(bytes[pos + k]) << (8 * k);
    pos += 4;
    return v;
  }
  std::uint64_t u64(const char* what) {
    need(8, what);
    std::uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(bytes[pos + k]) << (8 * k);
    pos += 8;
    return v;
  }
  std::string str(std::uint32_t max_length, const char* what) {
    const std::uint32_t n = u32(what);
    if (n > max_length) {
      throw CheckpointError("loadCheckpoint: " + std::string(what) + " length " +
                            std::to_string(n) + " exceeds the limit " + std::to_string(max_length));
    }
    need(n, what);
    std::string s(reinterpret_cast<const char*>(bytes.data() + pos), n);
    pos += n;
    return s;
  }
  std::vector<float> floats(std::uint64_t count, const char* what) {
    if (count > (end - pos) / 4) need(static_cast<std::size_t>(count) * 4, what);
    std::vector<float> v(static_cast<std::size_t>(count));
    for (float& f : v) f = std::bit_cast<float>(u32(what));
    return v;
  }
};

std::size_t parameterCount(const ModelHeader& header) {
  std::size_t total = 0;
  for (const auto& [name, dims] : Model::expectedTensors(header)) {
    std::size_t n = 1;
    for (auto d : dims) n *= d;
    total += n;
  }
  return total;
}

}  // namespace

// ---- Adam -----------------------------------------------------------------------------------

void AdamOptions::validate() const {
  require(finite(beta1) && beta1 >= 0.0 && beta1 < 1.0,
          "AdamOptions: beta1 = " + std::to_string(beta1) + " is not in [0, 1)");
  require(finite(beta2) && beta2 >= 0.0 && beta2 < 1.0,
          "AdamOptions: beta2 = " + std::to_string(beta2) + " is not in [0, 1)");
  require(finite(eps) && eps > 0.0, "AdamOptions: eps = " + std::to_string(eps) + " must be > 0");
  require(finite(weight_decay) && weight_decay >= 0.0,
          "AdamOptions: weight_decay = " + std::to_string(weight_decay) + " must be >= 0");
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
  require(finite(base_lr) && base_lr > 0.0,
          "LrSchedule: base_lr = " + std::to_string(base_lr) + " must be finite and > 0");
  if (kind == Kind::Step) {
    require(step_size >= 1, "LrSchedule: step_size must be >= 1");
    require(finite(gamma) && gamma > 0.0 && gamma <= 1.0,
            "LrSchedule: gamma = " + std::to_string(gamma) + " is not in (0, 1]");
  }
  if (kind == Kind::Cosine) {
    require(total_steps > warmup_steps, "LrSchedule: cosine needs total_steps (" +
                                            std::to_string(total_steps) + ") > warmup_steps (" +
                                            std::to_string(warmup_steps) + ")");
    require(finite(min_lr) && min_lr >= 0.0 && min_lr <= base_lr,
            "LrSchedule: min_lr = " + std::to_string(min_lr) + " is not in [0, base_lr]");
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

// ---- Checkpoints ----------------------------------------------------------------------------

std::vector<std::uint8_t> saveCheckpointToBytes(const TrainingState& state) {
  const std::vector<std::uint8_t> model = saveModelToBytes(state.model);  // checks the model
  const std::size_t n = parameterCount(state.model.header);
  require(state.adam_m.size() == n && state.adam_v.size() == n,
          "saveCheckpoint: the model has " + std::to_string(n) + " parameters but the moments " +
              std::to_string(state.adam_m.size()) + " and " + std::to_string(state.adam_v.size()));
  require(state.rng_state.size() <= kMaxRngStateBytes, "saveCheckpoint: rng_state is too long");
  require(state.metadata.size() <= kMaxMetadataEntries,
          "saveCheckpoint: too many metadata entries");
  Writer w;
  w.raw(kCheckpointMagic, sizeof kCheckpointMagic);
  w.u32(kCheckpointFormatVersion);
  w.u64(model.size());
  w.raw(model.data(), model.size());
  w.u64(state.step);
  w.u64(n);
  w.floats(state.adam_m);
  w.floats(state.adam_v);
  w.str(state.rng_state);
  w.u32(static_cast<std::uint32_t>(state.metadata.size()));
  for (const auto& [k, v] : state.metadata) {
    require(k.size() <= kMaxMetadataBytes && v.size() <= kMaxMetadataBytes,
            "saveCheckpoint: metadata entry '" + k.substr(0, 64) + "' is too long");
    w.str(k);
    w.str(v);
  }
  w.u32(crc32(w.bytes.data(), w.bytes.size()));
  return std::move(w.bytes);
}

TrainingState loadCheckpointFromBytes(const std::vector<std::uint8_t>& bytes) {
  constexpr std::size_t kFixed = sizeof kCheckpointMagic + 4;
  if (bytes.size() < kFixed + 4) {
    throw CheckpointError("loadCheckpoint: " + std::to_string(bytes.size()) +
                          " bytes is too short for a checkpoint (at least " +
                          std::to_string(kFixed + 4) + ")");
  }
  if (std::memcmp(bytes.data(), kCheckpointMagic, sizeof kCheckpointMagic) != 0) {
    throw CheckpointError("loadCheckpoint: bad magic: expected \"SNGNNCKP\"");
  }
  Reader r{bytes, sizeof kCheckpointMagic, bytes.size() - 4};
  const std::uint32_t version = r.u32("format version");
  if (version != kCheckpointFormatVersion) {
    throw CheckpointError("loadCheckpoint: format version " + std::to_string(version) +
                          ", this build reads version " + std::to_string(kCheckpointFormatVersion));
  }
  std::uint32_t stored_crc = 0;
  for (int k = 0; k < 4; ++k) stored_crc |= static_cast<std::uint32_t>(bytes[r.end + k]) << (8 * k);
  const std::uint32_t crc = crc32(bytes.data(), r.end);
  if (crc != stored_crc) {
    std::ostringstream os;
    os << "loadCheckpoint: CRC mismatch (stored 0x" << std::hex << stored_crc << ", computed 0x"
       << crc << "): the file is corrupt";
    throw CheckpointError(os.str());
  }
  TrainingState s;
  const std::uint64_t model_size = r.u64("model length");
  if (model_size > r.end - r.pos) r.need(r.end - r.pos + 1, "model");
  const std::vector<std::uint8_t> model(
      bytes.begin() + static_cast<std::ptrdiff_t>(r.pos),
      bytes.begin() + static_cast<std::ptrdiff_t>(r.pos + model_size));
  r.pos += static_cast<std::size_t>(model_size);
  try {
    s.model = loadModelFromBytes(model);
  } catch (const std::exception& e) {
    throw CheckpointError(std::string("loadCheckpoint: embedded model: ") + e.what());
  }
  s.step = r.u64("step");
  const std::uint64_t n = r.u64("parameter count");
  const std::size_t expected = parameterCount(s.model.header);
  if (n != expected) {
    throw CheckpointError("loadCheckpoint: parameter count " + std::to_string(n) +
                          ", the embedded model has " + std::to_string(expected));
  }
  s.adam_m = r.floats(n, "Adam first moments");
  s.adam_v = r.floats(n, "Adam second moments");
  s.rng_state = r.str(kMaxRngStateBytes, "RNG state");
  const std::uint32_t entries = r.u32("metadata count");
  if (entries > kMaxMetadataEntries) {
    throw CheckpointError("loadCheckpoint: " + std::to_string(entries) +
                          " metadata entries exceed the limit " +
                          std::to_string(kMaxMetadataEntries));
  }
  for (std::uint32_t k = 0; k < entries; ++k) {
    std::string key = r.str(kMaxMetadataBytes, "metadata key");
    s.metadata[key] = r.str(kMaxMetadataBytes, "metadata value");
  }
  if (r.pos != r.end) {
    throw CheckpointError("loadCheckpoint: " + std::to_string(r.end - r.pos) +
                          " unexpected bytes before the CRC");
  }
  return s;
}

void saveCheckpoint(const TrainingState& state, const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = saveCheckpointToBytes(state);
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw CheckpointError("saveCheckpoint: cannot open '" + tmp.string() + "' for writing");
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw CheckpointError("saveCheckpoint: writing '" + tmp.string() + "' failed");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw CheckpointError("saveCheckpoint: cannot rename '" + tmp.string() + "' to '" +
                          path.string() + "'");
  }
}

TrainingState loadCheckpoint(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError("loadCheckpoint: cannot open '" + path.string() + "'");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
  if (in.bad()) throw CheckpointError("loadCheckpoint: reading '" + path.string() + "' failed");
  try {
    return loadCheckpointFromBytes(bytes);
  } catch (const CheckpointError& e) {
    throw CheckpointError(std::string(e.what()) + " ('" + path.string() + "')");
  }
}

// ---- Trainer --------------------------------------------------------------------------------

void TrainerOptions::validate() const {
  require(threads >= 1 && threads <= 256,
          "TrainerOptions: threads = " + std::to_string(threads) + " is not in [1, 256]");
  require(samples_per_slot >= 1 && samples_per_slot <= 4096,
          "TrainerOptions: samples_per_slot = " + std::to_string(samples_per_slot) +
              " is not in [1, 4096]");
  require(finite(max_grad_norm) && max_grad_norm >= 0.0,
          "TrainerOptions: max_grad_norm = " + std::to_string(max_grad_norm) + " must be >= 0");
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
