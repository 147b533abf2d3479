// Checkpoints (checkpoint.hpp): the file format written with ByteWriter, read with
// ByteReader<CheckpointError>, saved with writeFileAtomic.
#include "sngnn2d/training/checkpoint.hpp"

#include <cstring>
#include <span>
#include <sstream>
#include <string>

#include "sngnn2d/base/byte_io.hpp"
#include "sngnn2d/base/check.hpp"
#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/errors.hpp"

namespace sngnn2d::training {
namespace {

constexpr char kCheckpointMagic[8] = {'S', 'N', 'G', 'N', 'N', 'C', 'K', 'P'};
constexpr std::uint32_t kMaxRngStateBytes = 1u << 16;
constexpr std::uint32_t kMaxMetadataEntries = 4096;
constexpr std::uint32_t kMaxMetadataBytes = 1u << 20;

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

std::vector<std::uint8_t> saveCheckpointToBytes(const TrainingState& state) {
  const std::vector<std::uint8_t> model = saveModelToBytes(state.model);  // checks the model
  const std::size_t n = parameterCount(state.model.header);
  if (state.adam_m.size() != n || state.adam_v.size() != n) {
    throw ConfigError("saveCheckpoint: the model has " + std::to_string(n) +
                      " parameters but the moments " + std::to_string(state.adam_m.size()) +
                      " and " + std::to_string(state.adam_v.size()));
  }
  check::that(state.rng_state.size() <= kMaxRngStateBytes, "saveCheckpoint", "rng_state length",
              static_cast<double>(state.rng_state.size()),
              "must be <= " + std::to_string(kMaxRngStateBytes));
  check::that(state.metadata.size() <= kMaxMetadataEntries, "saveCheckpoint", "metadata entries",
              static_cast<double>(state.metadata.size()),
              "must be <= " + std::to_string(kMaxMetadataEntries));
  ByteWriter w;
  w.raw(kCheckpointMagic, sizeof kCheckpointMagic);
  w.u32(kCheckpointFormatVersion);
  w.u64(model.size());
  w.raw(model.data(), model.size());
  w.u64(state.step);
  w.u64(n);
  w.f32s(state.adam_m);
  w.f32s(state.adam_v);
  w.str(state.rng_state);
  w.u32(static_cast<std::uint32_t>(state.metadata.size()));
  for (const auto& [k, v] : state.metadata) {
    if (k.size() > kMaxMetadataBytes || v.size() > kMaxMetadataBytes) {
      throw ConfigError("saveCheckpoint: metadata entry '" + k.substr(0, 64) + "' is longer than " +
                        std::to_string(kMaxMetadataBytes) + " bytes");
    }
    w.str(k);
    w.str(v);
  }
  w.crc();
  return std::move(w.bytes());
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
  // The payload: everything before the CRC. Offsets in messages count from the file's start.
  const std::size_t end = bytes.size() - 4;
  ByteReader<CheckpointError> r(std::span<const std::uint8_t>(bytes.data(), end), "loadCheckpoint");
  r.bytes(sizeof kCheckpointMagic, "magic");
  const std::uint32_t version = r.u32("format version");
  if (version != kCheckpointFormatVersion) {
    throw CheckpointError("loadCheckpoint: format version " + std::to_string(version) +
                          ", this build reads version " + std::to_string(kCheckpointFormatVersion));
  }
  ByteReader<CheckpointError> tail(std::span<const std::uint8_t>(bytes).subspan(end),
                                   "loadCheckpoint");
  const std::uint32_t stored_crc = tail.u32("CRC");
  const std::uint32_t crc = crc32(bytes.data(), end);
  if (crc != stored_crc) {
    std::ostringstream os;
    os << "loadCheckpoint: CRC mismatch (stored 0x" << std::hex << stored_crc << ", computed 0x"
       << crc << "): the file is corrupt";
    throw CheckpointError(os.str());
  }
  TrainingState s;
  const std::uint64_t model_size = r.u64("model length");
  if (model_size > r.remaining()) r.bytes(r.remaining() + 1, "model");  // throws, naming it
  const std::uint8_t* model = r.bytes(static_cast<std::size_t>(model_size), "model");
  try {
    s.model = loadModelFromBytes(std::vector<std::uint8_t>(model, model + model_size));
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
  s.adam_m = r.f32s(n, "Adam first moments");
  s.adam_v = r.f32s(n, "Adam second moments");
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
  if (r.remaining() != 0) {
    throw CheckpointError("loadCheckpoint: " + std::to_string(r.remaining()) +
                          " unexpected bytes before the CRC");
  }
  return s;
}

void saveCheckpoint(const TrainingState& state, const std::filesystem::path& path) {
  const std::vector<std::uint8_t> bytes = saveCheckpointToBytes(state);
  try {
    writeFileAtomic(path, bytes);
  } catch (const FileError& e) {
    throw CheckpointError(std::string("saveCheckpoint: ") + e.what());
  }
}

TrainingState loadCheckpoint(const std::filesystem::path& path) {
  std::vector<std::uint8_t> bytes;
  try {
    bytes = readFileBytes(path);
  } catch (const FileError& e) {
    throw CheckpointError(std::string("loadCheckpoint: ") + e.what());
  }
  try {
    return loadCheckpointFromBytes(bytes);
  } catch (const CheckpointError& e) {
    throw CheckpointError(std::string(e.what()) + " ('" + path.string() + "')");
  }
}

}  // namespace sngnn2d::training
