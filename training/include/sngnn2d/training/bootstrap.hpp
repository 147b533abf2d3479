// Bootstrapping the 2D dataset from SNGNN-1D (paper section III-C).
//
// The acceptability map of a scene is sampled from a 1D model: cell (r, c) is the 1D model's
// score of the scene shifted so that the robot stands at cellCentre(r, c) (heading unchanged):
// every entity and wall point p becomes p - cellCentre(r, c). The 5329 shifted scenes share one
// graph structure (the 1D graph's edges do not depend on positions), so they are evaluated as
// one batch: the structure is replicated and only the position features differ.
//
// ## A bootstrap folder (runBootstrap writes it, readBootstrapSet reads it)
//   index.json        {"format": "sngnn2d-bootstrap-1" (kBootstrapFormat), "scenes_file": ...,
//                      "model": "<name> <version>", "num_scenes": N, "shard_size": S,
//                      "shards": [{"file": "shard-00000.bin", "count": C}, ...]
//                      [, "teacher": {"rules": "constant-velocity-1", "times_s": [...],
//                         "tau_s": ..., "heading_min_speed_mps": ..., "wall_margin_m": ...}]}
//                     listing the finished shards; rewritten (atomically) after every shard.
//                     "teacher" is there only for a dynamic run (BootstrapJob::teacher): the
//                     maps are then the dynamic teacher's labels (teacher.hpp), and the scenes'
//                     JSON in the shards carries the humans' vx, vy.
//   shard-KKKKK.bin   scenes [K * S, min(N, (K + 1) * S)) of the scenes file, those that passed
//                     validation, in order.
// Readers check the format tag and refuse another one (BootstrapFormatError).
//
// ## Shard files (written atomically: a killed run leaves a whole shard or none), little-endian:
//   magic "SNGNNBS1" | u32 version (1) | u32 count | u32 map side (73)
//   count times: u32 scene index | u32 length L | L bytes SocNav1 JSON | 73*73 float32 map
//   u32 CRC-32 of everything before it
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "sngnn2d/graph.hpp"
#include "sngnn2d/layers.hpp"
#include "sngnn2d/model.hpp"
#include "sngnn2d/scene.hpp"
#include "sngnn2d/training/teacher.hpp"
#include "sngnn2d/types.hpp"
#include "sngnn2d/validate.hpp"

namespace sngnn2d::training {

/// Samples acceptability maps from a 1D model. Not thread-safe: use one sampler per thread
/// (construction is cheap).
class MapSampler {
 public:
  /// @param batch  shifted scenes evaluated in one pass (memory ~ batch x nodes x width floats)
  /// @throws ConfigError when the model is not a 1d model or batch < 1.
  explicit MapSampler(const Model& model_1d, int batch = 1024, SceneLimits limits = {});

  /// The kMapSize x kMapSize acceptability map of `scene` in the engine's cell order.
  /// @throws InvalidSceneError when the scene fails validation.
  void sample(const Scene& scene, MapF& out);
  MapF sample(const Scene& scene);

 private:
  int batch_;
  SceneLimits limits_;
  GraphBuilder builder_;
  std::vector<RgcnLayer> layers_;
  double position_scale_m_;
  int max_width_ = 0;
  // Workspace, reused across calls.
  Graph base_;
  Graph batch_graph_;
  std::vector<float> a_, b_, scratch_;
};

/// One sample of the bootstrapped set.
struct BootstrapSample {
  std::uint32_t scene_index = 0;
  Scene scene;
  MapF map;  ///< acceptability, kMapSize x kMapSize
};

/// The format tag of a bootstrap folder's index.json.
inline constexpr std::string_view kBootstrapFormat = "sngnn2d-bootstrap-1";

/// A bootstrap folder, its index or one of its shards is unreadable, corrupt or does not fit
/// the job. The message names the function, the file and what is wrong.
class BootstrapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// index.json carries another format tag than kBootstrapFormat (or none).
class BootstrapFormatError : public BootstrapError {
 public:
  /// @param found  the tag read, "" when index.json has none
  BootstrapFormatError(const std::string& where, std::filesystem::path file, std::string found);
  const std::filesystem::path& file() const { return file_; }
  const std::string& found() const { return found_; }
  std::string_view expected() const { return kBootstrapFormat; }

 private:
  std::filesystem::path file_;
  std::string found_;
};

/// Writes a shard atomically (writeFileAtomic).
/// @throws ConfigError when a map is not kMapSize x kMapSize; FileError on I/O failure.
void writeShard(const std::filesystem::path& path, const std::vector<BootstrapSample>& samples);

/// Reads and checks a shard (magic, version, sizes, CRC, every scene parses).
/// @throws BootstrapError naming the file and what is wrong; FileError when it cannot be read.
std::vector<BootstrapSample> readShard(const std::filesystem::path& path);

/// The shard file name of shard k: "shard-00042.bin".
std::string shardName(std::size_t k);

/// Reads every shard of a bootstrap folder listed in its index.json, in shard order.
/// @throws BootstrapFormatError when the index's format tag is not kBootstrapFormat;
///         BootstrapError when the index or a shard is missing, corrupt or disagrees with the
///         index (shard count); FileError when a file cannot be read.
std::vector<BootstrapSample> readBootstrapSet(const std::filesystem::path& dir);

// ---- The resumable driver -------------------------------------------------------------------

/// What runBootstrap() does: sample the map of every scene of `scenes_file` with `model`.
struct BootstrapJob {
  Model model;                        ///< the 1d model the maps are sampled from
  std::filesystem::path scenes_file;  ///< SocNav1 JSON lines (scores not needed)
  std::filesystem::path out_dir;      ///< created when missing; shards and index.json
  std::size_t shard_size = 256;       ///< scenes per shard (>= 1)
  int threads = 0;                    ///< worker threads, one shard each at a time (0: all cores)
  int batch = 1024;                   ///< shifted scenes per forward pass (MapSampler)
  /// Set: label each scene with the dynamic teacher (DynamicTeacher) with these options instead
  /// of sampling its static map; index.json records them and a resume must use the same.
  std::optional<TeacherOptions> teacher;
  /// @throws ConfigError naming the field: shard_size >= 1, threads >= 0, batch >= 1, the
  ///         model is a 1d model, and the teacher options (if any) are usable.
  void validate() const;
};

/// A step of runBootstrap(), reported to the caller's ProgressCallback.
struct BootstrapProgress {
  enum class Kind {
    Resuming,      ///< before sampling, when earlier shards are kept: `resumed` scenes are done
    ShardRedone,   ///< a shard file exists but does not read back: it is sampled again (message)
    SceneSkipped,  ///< a scene fails to parse or validate and is left out (message: file:line: why)
    ShardWritten,  ///< a shard was written and index.json updated (the counts advanced)
  };
  Kind kind = Kind::ShardWritten;
  std::size_t total = 0;    ///< scenes in the scenes file
  std::size_t resumed = 0;  ///< scenes in shards kept from an earlier run
  std::size_t sampled = 0;  ///< scenes of shards written by this run so far (skipped ones too)
  std::size_t failed = 0;   ///< scenes left out by this run so far
  std::size_t maps = 0;     ///< MapSampler maps computed by this run so far (dynamic: up to one
                            ///< per teacher time and scene; static: one per scene sampled)
  double seconds = 0.0;     ///< since sampling started
  std::string message;      ///< ShardRedone, SceneSkipped: what and why

  /// Scenes done, resumed ones included.
  std::size_t done() const { return resumed + sampled; }
  /// Sampling rate of this run [scenes/s] (0 before the first shard).
  double scenesPerSecond() const;
  /// Time left at the current rate [s] (0 when done or before the first shard).
  double etaSeconds() const;
};

/// Receives every BootstrapProgress, one call at a time (calls are serialised, but may come
/// from any worker thread). It should return quickly; it may be empty.
using ProgressCallback = std::function<void(const BootstrapProgress&)>;

/// What runBootstrap() did.
struct BootstrapResult {
  std::size_t total = 0;        ///< scenes in the scenes file
  std::size_t resumed = 0;      ///< scenes in shards kept from an earlier run
  std::size_t sampled = 0;      ///< scenes of the shards this run wrote (failed ones included)
  std::size_t failed = 0;       ///< scenes that failed to parse or validate: not in any shard
  std::size_t maps = 0;         ///< MapSampler maps computed (see BootstrapProgress::maps)
  std::size_t shards = 0;       ///< shards in the folder
  double seconds = 0.0;         ///< wall time of the sampling
  int threads = 1;              ///< threads used
  std::filesystem::path index;  ///< out_dir / "index.json"
};

/// Samples the maps of every scene of job.scenes_file into job.out_dir, resumably: scene k goes
/// to shard k / shard_size; a shard already in the folder that reads back whole is kept (the
/// shard a resumed run writes is byte for byte the one a full run writes, whatever the thread
/// count or batch); index.json lists the finished shards and is rewritten after each. Shards
/// are sampled in parallel (base parallelFor, one MapSampler per worker).
/// An index.json already in the folder must carry kBootstrapFormat, the same number of scenes
/// and shard size, and the same teacher settings (none for a static run), or nothing is done.
/// @throws ConfigError for an invalid job; std::runtime_error when the scenes file cannot be
///         read; BootstrapFormatError / BootstrapError when the folder holds another format or a
///         run with other settings; FileError when a shard or the index cannot be written.
BootstrapResult runBootstrap(const BootstrapJob& job, ProgressCallback progress = {});

}  // namespace sngnn2d::training
