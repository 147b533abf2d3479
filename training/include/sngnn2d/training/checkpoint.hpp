// Training checkpoints: everything needed to resume a run at the identical next step.
//
// ## Checkpoint file format (version 1), integers little-endian
//   offset  size  field
//   0       8     magic "SNGNNCKP"
//   8       4     uint32 format version (kCheckpointFormatVersion)
//   12      8     uint64 model length M
//   20      M     the model (parameters and header) in the model file format (model.hpp)
//   ...     8     uint64 optimiser step (updates done so far)
//   ...     8     uint64 parameter count P (must equal the model's)
//   ...     4P    float32 Adam first moments, in parameter order (network.hpp)
//   ...     4P    float32 Adam second moments
//   ...     4     uint32 RNG state length S, then S bytes: std::mt19937_64 state as text (the
//                 standard's operator<< form)
//   ...     4     uint32 metadata entry count K, then K times: uint32 length + key bytes,
//                 uint32 length + value bytes
//   end-4   4     uint32 CRC-32 (base/byte_io.hpp's crc32) of every byte before it
// The loader checks magic, version, every length against the bytes left, the CRC, the embedded
// model (loadModelFromBytes) and that P matches it, and names what it expected and what it found.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "sngnn2d/model.hpp"

namespace sngnn2d::training {

inline constexpr std::uint32_t kCheckpointFormatVersion = 1;

/// A checkpoint is missing, truncated, corrupt, of another version, or does not fit the trainer.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Everything needed to resume a run at the identical next step (with the same options and data
/// order; the options themselves are the caller's).
struct TrainingState {
  Model model;                                  ///< the parameters, with the header
  std::uint64_t step = 0;                       ///< updates done so far
  std::vector<float> adam_m;                    ///< first moments, parameter order
  std::vector<float> adam_v;                    ///< second moments
  std::string rng_state;                        ///< the trainer's std::mt19937_64, as text
  std::map<std::string, std::string> metadata;  ///< the caller's (epoch, position, ...)
};

/// @throws ConfigError when the model does not check() or the moment sizes differ from it.
std::vector<std::uint8_t> saveCheckpointToBytes(const TrainingState& state);
/// @throws CheckpointError naming what was expected and what was found.
TrainingState loadCheckpointFromBytes(const std::vector<std::uint8_t>& bytes);
/// Writes `path` atomically (writeFileAtomic: a temporary file in the same folder, fsync,
/// rename), so a run killed while saving keeps its previous checkpoint.
/// @throws CheckpointError on I/O failure; ConfigError as saveCheckpointToBytes.
void saveCheckpoint(const TrainingState& state, const std::filesystem::path& path);
/// @throws CheckpointError when the file cannot be read or is not a valid checkpoint.
TrainingState loadCheckpoint(const std::filesystem::path& path);

}  // namespace sngnn2d::training
