// MapSampler, the shard and index formats, and the resumable driver runBootstrap()
// (bootstrap.hpp).
#include "sngnn2d/training/bootstrap.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <stdexcept>

#include "sngnn2d/base/byte_io.hpp"
#include "sngnn2d/base/check.hpp"
#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/base/parallel.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/socnav1.hpp"

namespace sngnn2d::training {
namespace {

// Position feature columns (x, y) of each entity block.
constexpr int kPositionColumns[3] = {feature::kHuman, feature::kObject, feature::kWall};

constexpr char kShardMagic[8] = {'S', 'N', 'G', 'N', 'N', 'B', 'S', '1'};
constexpr std::uint32_t kShardVersion = 1;
constexpr std::size_t kShardHeaderBytes = 20;            // magic, version, count, map side
constexpr std::uint32_t kMaxSceneJsonBytes = 64u << 20;  // one scene's SocNav1 JSON
constexpr std::uintmax_t kMaxIndexBytes = 64u << 20;

}  // namespace

MapSampler::MapSampler(const Model& model_1d, int batch, SceneLimits limits)
    : batch_(batch),
      limits_(limits),
      builder_(graphGeometryOf(model_1d.header)),
      position_scale_m_(model_1d.header.position_scale_m) {
  if (model_1d.header.kind != ModelKind::Score1D) {
    throw ConfigError("MapSampler: model '" + model_1d.header.name + "' is a " +
                      toString(model_1d.header.kind) + " model; sampling needs a 1d model");
  }
  if (batch_ < 1)
    throw ConfigError("MapSampler: batch = " + std::to_string(batch) + " must be >= 1");
  model_1d.check();
  const ModelHeader& h = model_1d.header;
  for (std::size_t l = 0; l + 1 < h.gnn_widths.size(); ++l) {
    const bool last = l + 2 == h.gnn_widths.size();
    layers_.push_back(RgcnLayer::fromModel(model_1d, static_cast<int>(l),
                                           last ? h.gnn_output_activation : h.hidden_activation));
  }
  max_width_ = *std::max_element(h.gnn_widths.begin(), h.gnn_widths.end());
}

MapF MapSampler::sample(const Scene& scene) {
  MapF out(kMapSize, kMapSize);
  sample(scene, out);
  return out;
}

void MapSampler::sample(const Scene& scene, MapF& out) {
  validateScene(scene, limits_);
  if (out.rows() != kMapSize || out.cols() != kMapSize) out.resize(kMapSize, kMapSize);
  builder_.build(scene, base_);
  const int n = base_.num_nodes;
  for (int first = 0; first < kMapCells; first += batch_) {
    const int count = std::min(batch_, kMapCells - first);
    // Replicate the structure `count` times, node indices offset by n per copy.
    Graph& g = batch_graph_;
    g.grid_n = 0;
    g.num_nodes = n * count;
    g.room_node = base_.room_node;
    for (int r = 0; r < kNumRelations; ++r) {
      const RelationEdges& src = base_.relations[r];
      RelationEdges& dst = g.relations[r];
      dst.clear();
      const int d = static_cast<int>(src.dst.size());
      const int e = static_cast<int>(src.src.size());
      if (d == 0) {
        dst.offsets.push_back(0);
        continue;
      }
      for (int b = 0; b < count; ++b) {
        for (int k = 0; k < d; ++k) {
          dst.dst.push_back(src.dst[k] + b * n);
          dst.offsets.push_back(src.offsets[k] + b * e);
        }
        for (int k = 0; k < e; ++k) dst.src.push_back(src.src[k] + b * n);
        dst.norm.insert(dst.norm.end(), src.norm.begin(), src.norm.end());
      }
      dst.offsets.push_back(count * e);
    }
    // Features: the base rows with every entity's position shifted by the cell centre.
    const auto nf = static_cast<std::size_t>(base_.num_features);
    g.schema = base_.schema;
    g.num_features = base_.num_features;
    g.features.resize(static_cast<std::size_t>(g.num_nodes) * nf);
    for (int b = 0; b < count; ++b) {
      const int cell = first + b;
      const Point2 shift = cellCentre({cell / kMapSize, cell % kMapSize}) / position_scale_m_;
      float* rows = g.features.data() + static_cast<std::size_t>(b) * n * nf;
      std::copy(base_.features.begin(), base_.features.end(), rows);
      for (int node = 0; node < n; ++node) {
        const NodeType t = base_.types[node];
        const int block = t == NodeType::Human    ? kPositionColumns[0]
                          : t == NodeType::Object ? kPositionColumns[1]
                          : t == NodeType::Wall   ? kPositionColumns[2]
                                                  : -1;
        if (block < 0) continue;
        float* row = rows + static_cast<std::size_t>(node) * nf;
        row[block] -= static_cast<float>(shift.x());
        row[block + 1] -= static_cast<float>(shift.y());
      }
    }
    const std::size_t need = static_cast<std::size_t>(g.num_nodes) * max_width_;
    if (a_.size() < need) a_.resize(need);
    if (b_.size() < need) b_.resize(need);
    ConstRowMap h(g.features.data(), g.num_nodes, g.num_features);
    float* next = a_.data();
    float* other = b_.data();
    for (const RgcnLayer& layer : layers_) {
      RowMap o(next, g.num_nodes, layer.out);
      rgcnForward(g, layer, h, o, scratch_);
      new (&h) ConstRowMap(next, g.num_nodes, layer.out);
      std::swap(next, other);
    }
    for (int b = 0; b < count; ++b) {
      const int cell = first + b;
      out(cell / kMapSize, cell % kMapSize) = h(b * n + base_.room_node, 0);
    }
  }
}

// ---- Shards and the index --------------------------------------------------------------------

BootstrapFormatError::BootstrapFormatError(const std::string& where, std::filesystem::path file,
                                           std::string found)
    : BootstrapError(where + ": '" + file.string() + "': format tag " +
                     (found.empty() ? std::string("missing") : "\"" + found + "\"") +
                     ", expected \"" + std::string(kBootstrapFormat) + "\""),
      file_(std::move(file)),
      found_(std::move(found)) {}

void writeShard(const std::filesystem::path& path, const std::vector<BootstrapSample>& samples) {
  ByteWriter w;
  w.raw(kShardMagic, sizeof kShardMagic);
  w.u32(kShardVersion);
  w.u32(static_cast<std::uint32_t>(samples.size()));
  w.u32(kMapSize);
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const BootstrapSample& s = samples[k];
    if (s.map.rows() != kMapSize || s.map.cols() != kMapSize) {
      throw ConfigError("writeShard: sample " + std::to_string(k) + " (scene " +
                        std::to_string(s.scene_index) + "): the map is " +
                        std::to_string(s.map.rows()) + " x " + std::to_string(s.map.cols()) +
                        ", expected 73 x 73");
    }
    w.u32(s.scene_index);
    w.str(toSocNav1(s.scene));
    w.f32s(std::span<const float>(s.map.data(), kMapCells));
  }
  w.crc();
  writeFileAtomic(path, w.bytes());
}

std::vector<BootstrapSample> readShard(const std::filesystem::path& path) {
  const std::string where = "readShard: '" + path.string() + "'";
  const auto fail = [&](const std::string& m) { throw BootstrapError(where + ": " + m); };
  const std::vector<std::uint8_t> bytes = readFileBytes(path);
  if (bytes.size() < kShardHeaderBytes + 4) fail("too short");
  if (std::memcmp(bytes.data(), kShardMagic, sizeof kShardMagic) != 0) {
    fail("bad magic, not a bootstrap shard");
  }
  const std::size_t end = bytes.size() - 4;  // the CRC follows the payload
  ByteReader<BootstrapError> r(std::span<const std::uint8_t>(bytes.data(), end), where);
  r.bytes(sizeof kShardMagic, "magic");
  const std::uint32_t version = r.u32("version");
  if (version != kShardVersion) {
    fail("version " + std::to_string(version) + ", expected " + std::to_string(kShardVersion));
  }
  ByteReader<BootstrapError> tail(std::span<const std::uint8_t>(bytes).subspan(end), where);
  if (crc32(bytes.data(), end) != tail.u32("CRC")) fail("checksum mismatch");
  const std::uint32_t count = r.u32("count");
  const std::uint32_t side = r.u32("map side");
  if (side != kMapSize) fail("map side " + std::to_string(side) + " is not 73");
  std::vector<BootstrapSample> samples;
  for (std::uint32_t k = 0; k < count; ++k) {
    BootstrapSample s;
    s.scene_index = r.u32("scene index");
    const std::string json = r.str(kMaxSceneJsonBytes, "scene JSON");
    const std::vector<float> map = r.f32s(kMapCells, "map");
    try {
      s.scene = parseSocNav1(json);
    } catch (const std::exception& e) {
      fail("sample " + std::to_string(k) + " (scene " + std::to_string(s.scene_index) +
           "): " + e.what());
    }
    s.map.resize(kMapSize, kMapSize);
    std::copy(map.begin(), map.end(), s.map.data());
    samples.push_back(std::move(s));
  }
  if (r.remaining() != 0) fail(std::to_string(r.remaining()) + " trailing bytes");
  return samples;
}

std::string shardName(std::size_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "shard-%05zu.bin", k);
  return buf;
}

namespace {

// index.json of a bootstrap folder, its format tag checked.
nlohmann::json readIndex(const std::filesystem::path& file, const std::string& where) {
  const std::vector<std::uint8_t> bytes = readFileBytes(file, kMaxIndexBytes);
  nlohmann::json index;
  try {
    index = nlohmann::json::parse(bytes.begin(), bytes.end());
  } catch (const std::exception& e) {
    throw BootstrapError(where + ": '" + file.string() + "' is not JSON: " + e.what());
  }
  if (!index.is_object()) {
    throw BootstrapError(where + ": '" + file.string() + "' is not a JSON object");
  }
  const auto tag = index.find("format");
  const std::string found = tag != index.end() && tag->is_string() ? tag->get<std::string>() : "";
  if (found != kBootstrapFormat) throw BootstrapFormatError(where, file, found);
  return index;
}

// index[key] as an unsigned count, or BootstrapError naming the file and the key.
std::size_t indexCount(const nlohmann::json& object, const char* key,
                       const std::filesystem::path& file, const std::string& where) {
  const auto it = object.find(key);
  if (it == object.end() || !it->is_number_unsigned()) {
    throw BootstrapError(where + ": '" + file.string() + "': \"" + key +
                         "\" is missing or not a count");
  }
  return it->get<std::size_t>();
}

}  // namespace

std::vector<BootstrapSample> readBootstrapSet(const std::filesystem::path& dir) {
  const std::string where = "readBootstrapSet";
  const std::filesystem::path file = dir / "index.json";
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    throw BootstrapError(where + ": no index.json in '" + dir.string() + "'");
  }
  const nlohmann::json index = readIndex(file, where);
  const auto shards = index.find("shards");
  if (shards == index.end() || !shards->is_array()) {
    throw BootstrapError(where + ": '" + file.string() + "': \"shards\" is missing or not a list");
  }
  std::vector<BootstrapSample> all;
  for (const nlohmann::json& shard : *shards) {
    const auto name = shard.is_object() ? shard.find("file") : shard.end();
    if (!shard.is_object() || name == shard.end() || !name->is_string() ||
        std::filesystem::path(name->get<std::string>()).filename() != name->get<std::string>()) {
      throw BootstrapError(where + ": '" + file.string() +
                           "': a shard entry without a file name: " + shard.dump());
    }
    const std::size_t count = indexCount(shard, "count", file, where);
    std::vector<BootstrapSample> part = readShard(dir / name->get<std::string>());
    if (part.size() != count) {
      throw BootstrapError(where + ": '" + (dir / name->get<std::string>()).string() + "' holds " +
                           std::to_string(part.size()) + " samples, index.json says " +
                           std::to_string(count));
    }
    for (auto& s : part) all.push_back(std::move(s));
  }
  return all;
}

// ---- The resumable driver -------------------------------------------------------------------

namespace {

/// The teacher settings as index.json records them ("rules" names the motion rules of
/// teacher.hpp, so that a later change of the rules cannot resume an older folder).
nlohmann::json teacherJson(const TeacherOptions& o) {
  return {{"rules", "constant-velocity-1"},
          {"times_s", o.times_s},
          {"tau_s", o.tau_s},
          {"heading_min_speed_mps", o.heading_min_speed_mps},
          {"wall_margin_m", o.wall_margin_m}};
}

/// One worker's labeller: the static MapSampler or the dynamic teacher.
class Labeller {
 public:
  explicit Labeller(const BootstrapJob& job) {
    if (job.teacher) {
      teacher_.emplace(job.model, *job.teacher, job.batch);
    } else {
      sampler_.emplace(job.model, job.batch);
    }
  }
  void label(const Scene& scene, MapF& out) {
    if (teacher_) {
      teacher_->label(scene, out);
    } else {
      sampler_->sample(scene, out);
      ++static_maps_;
    }
  }
  std::size_t maps() const { return teacher_ ? teacher_->samplesTaken() : static_maps_; }

 private:
  std::optional<MapSampler> sampler_;
  std::optional<DynamicTeacher> teacher_;
  std::size_t static_maps_ = 0;
};

}  // namespace

void BootstrapJob::validate() const {
  constexpr const char* kWhere = "BootstrapJob";
  if (teacher) teacher->validate();
  if (model.header.kind != ModelKind::Score1D) {
    throw ConfigError("BootstrapJob: model '" + model.header.name + "' is a " +
                      toString(model.header.kind) + " model; the bootstrap samples a 1d model");
  }
  check::that(shard_size >= 1, kWhere, "shard_size", static_cast<double>(shard_size),
              "must be >= 1");
  check::that(threads >= 0, kWhere, "threads", threads, "must be >= 0 (0: all cores)");
  check::that(batch >= 1, kWhere, "batch", batch, "must be >= 1");
}

double BootstrapProgress::scenesPerSecond() const {
  return sampled > 0 ? static_cast<double>(sampled) / std::max(seconds, 1e-9) : 0.0;
}

double BootstrapProgress::etaSeconds() const {
  const double rate = scenesPerSecond();
  return rate > 0.0 && done() < total ? static_cast<double>(total - done()) / rate : 0.0;
}

BootstrapResult runBootstrap(const BootstrapJob& job, ProgressCallback progress) {
  using Clock = std::chrono::steady_clock;
  const std::string where = "runBootstrap";
  job.validate();
  const std::vector<SocNav1Record> records = readSocNav1File(job.scenes_file);
  std::filesystem::create_directories(job.out_dir);
  const std::size_t n = records.size();
  const std::size_t size = job.shard_size;
  const std::size_t shards = (n + size - 1) / size;
  const auto firstOf = [&](std::size_t k) { return k * size; };
  const auto endOf = [&](std::size_t k) { return std::min(n, (k + 1) * size); };

  BootstrapResult result;
  result.total = n;
  result.shards = shards;
  result.index = job.out_dir / "index.json";
  BootstrapProgress state;
  state.total = n;
  std::mutex mutex;  // guards state, done, counts, the index file and progress calls
  const auto report = [&](BootstrapProgress::Kind kind, std::string message) {
    if (!progress) return;
    BootstrapProgress p = state;
    p.kind = kind;
    p.message = std::move(message);
    progress(p);
  };

  // An earlier run in this folder must be of this format and these settings.
  std::error_code ec;
  if (std::filesystem::exists(result.index, ec)) {
    const nlohmann::json old = readIndex(result.index, where);
    const std::size_t old_n = indexCount(old, "num_scenes", result.index, where);
    const std::size_t old_size = indexCount(old, "shard_size", result.index, where);
    if (old_n != n || old_size != size) {
      throw BootstrapError(where + ": '" + result.index.string() + "' is of a run with " +
                           std::to_string(old_n) + " scenes in shards of " +
                           std::to_string(old_size) + ", this one has " + std::to_string(n) +
                           " scenes in shards of " + std::to_string(size) +
                           ": use another folder or the same settings");
    }
    const auto old_teacher = old.find("teacher");
    const std::string was = old_teacher == old.end() ? "static" : "teacher " + old_teacher->dump();
    const std::string is = job.teacher ? "teacher " + teacherJson(*job.teacher).dump() : "static";
    if (was != is) {
      throw BootstrapError(where + ": '" + result.index.string() + "' is of a run with " + was +
                           " labels, this one asks for " + is +
                           ": use another folder or the same settings");
    }
  }

  // Shards already there are kept when they read back whole and hold scenes of their slot.
  std::vector<std::size_t> counts(shards, 0);
  std::vector<bool> done(shards, false);
  std::vector<std::size_t> pending;
  for (std::size_t k = 0; k < shards; ++k) {
    const std::filesystem::path path = job.out_dir / shardName(k);
    if (std::filesystem::exists(path, ec)) {
      try {
        const std::vector<BootstrapSample> kept = readShard(path);
        for (const BootstrapSample& s : kept) {
          if (s.scene_index < firstOf(k) || s.scene_index >= endOf(k)) {
            throw BootstrapError("scene " + std::to_string(s.scene_index) +
                                 " does not belong to this shard");
          }
        }
        counts[k] = kept.size();
        done[k] = true;
        state.resumed += endOf(k) - firstOf(k);
        continue;
      } catch (const std::exception& e) {
        report(BootstrapProgress::Kind::ShardRedone, "redoing " + path.string() + ": " + e.what());
      }
    }
    pending.push_back(k);
  }
  result.resumed = state.resumed;
  if (state.resumed > 0) report(BootstrapProgress::Kind::Resuming, "");

  const std::string model_name = job.model.header.name + " " + job.model.header.version;
  const auto writeIndex = [&] {  // called with the mutex held
    nlohmann::json index;
    index["format"] = std::string(kBootstrapFormat);
    index["scenes_file"] = job.scenes_file.string();
    index["model"] = model_name;
    index["num_scenes"] = n;
    index["shard_size"] = size;
    if (job.teacher) index["teacher"] = teacherJson(*job.teacher);
    index["shards"] = nlohmann::json::array();
    for (std::size_t k = 0; k < shards; ++k) {
      if (done[k]) index["shards"].push_back({{"file", shardName(k)}, {"count", counts[k]}});
    }
    writeFileAtomic(result.index, index.dump(1) + "\n");
  };

  const int threads = job.threads > 0 ? job.threads : defaultThreadCount();
  result.threads = static_cast<int>(std::min<std::size_t>(
      static_cast<std::size_t>(threads), std::max<std::size_t>(pending.size(), 1)));
  std::vector<std::unique_ptr<Labeller>> samplers(static_cast<std::size_t>(threads));
  samplers[0] = std::make_unique<Labeller>(job);  // model errors come first
  const auto start = Clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  parallelFor(threads, pending.size(), [&](int worker, std::size_t task) {
    const std::size_t k = pending[task];
    auto& sampler = samplers[static_cast<std::size_t>(worker)];
    if (!sampler) sampler = std::make_unique<Labeller>(job);
    const std::size_t maps_before = sampler->maps();
    std::vector<BootstrapSample> samples;
    std::size_t bad = 0;
    for (std::size_t i = firstOf(k); i < endOf(k); ++i) {
      const SocNav1Record& rec = records[i];
      try {
        if (!rec.scene) throw ParseError(rec.error);
        BootstrapSample s;
        s.scene_index = static_cast<std::uint32_t>(i);
        s.scene = *rec.scene;
        sampler->label(s.scene, s.map);
        samples.push_back(std::move(s));
      } catch (const std::exception& e) {  // ParseError, InvalidSceneError
        std::lock_guard<std::mutex> lock(mutex);
        report(BootstrapProgress::Kind::SceneSkipped, job.scenes_file.string() + ":" +
                                                          std::to_string(rec.line_number) +
                                                          ": skipped: " + e.what());
        ++bad;
      }
    }
    writeShard(job.out_dir / shardName(k), samples);
    std::lock_guard<std::mutex> lock(mutex);
    done[k] = true;
    counts[k] = samples.size();
    state.sampled += endOf(k) - firstOf(k);
    state.failed += bad;
    state.maps += sampler->maps() - maps_before;
    state.seconds = elapsed();
    writeIndex();
    report(BootstrapProgress::Kind::ShardWritten, "");
  });
  {
    std::lock_guard<std::mutex> lock(mutex);
    writeIndex();  // also when every shard was kept
  }
  result.sampled = state.sampled;
  result.failed = state.failed;
  result.maps = state.maps;
  result.seconds = elapsed();
  return result;
}

}  // namespace sngnn2d::training
