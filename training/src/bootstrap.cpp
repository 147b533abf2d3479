#include "sngnn2d/training/bootstrap.hpp"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/socnav1.hpp"

namespace sngnn2d::training {
namespace {

// Position feature columns (x, y) of each entity block.
constexpr int kPositionColumns[3] = {feature::kHuman, feature::kObject, feature::kWall};

constexpr char kShardMagic[8] = {'S', 'N', 'G', 'N', 'N', 'B', 'S', '1'};
constexpr std::uint32_t kShardVersion = 1;

void putU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}
std::uint32_t getU32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24;
}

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
    g.features.resize(static_cast<std::size_t>(g.num_nodes) * kNumFeatures);
    for (int b = 0; b < count; ++b) {
      const int cell = first + b;
      const Point2 shift = cellCentre({cell / kMapSize, cell % kMapSize}) / position_scale_m_;
      float* rows = g.features.data() + static_cast<std::size_t>(b) * n * kNumFeatures;
      std::copy(base_.features.begin(), base_.features.end(), rows);
      for (int node = 0; node < n; ++node) {
        const NodeType t = base_.types[node];
        const int block = t == NodeType::Human    ? kPositionColumns[0]
                          : t == NodeType::Object ? kPositionColumns[1]
                          : t == NodeType::Wall   ? kPositionColumns[2]
                                                  : -1;
        if (block < 0) continue;
        float* row = rows + static_cast<std::size_t>(node) * kNumFeatures;
        row[block] -= static_cast<float>(shift.x());
        row[block + 1] -= static_cast<float>(shift.y());
      }
    }
    const std::size_t need = static_cast<std::size_t>(g.num_nodes) * max_width_;
    if (a_.size() < need) a_.resize(need);
    if (b_.size() < need) b_.resize(need);
    ConstRowMap h(g.features.data(), g.num_nodes, kNumFeatures);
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

std::string shardName(std::size_t k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "shard-%05zu.bin", k);
  return buf;
}

void writeShard(const std::filesystem::path& path, const std::vector<BootstrapSample>& samples) {
  std::vector<std::uint8_t> out(kShardMagic, kShardMagic + 8);
  putU32(out, kShardVersion);
  putU32(out, static_cast<std::uint32_t>(samples.size()));
  putU32(out, kMapSize);
  for (const BootstrapSample& s : samples) {
    if (s.map.rows() != kMapSize || s.map.cols() != kMapSize) {
      throw std::runtime_error("writeShard: a map is not 73 x 73");
    }
    putU32(out, s.scene_index);
    const std::string json = toSocNav1(s.scene);
    putU32(out, static_cast<std::uint32_t>(json.size()));
    out.insert(out.end(), json.begin(), json.end());
    const auto* bytes = reinterpret_cast<const std::uint8_t*>(s.map.data());
    out.insert(out.end(), bytes, bytes + sizeof(float) * kMapCells);  // little-endian host
  }
  putU32(out, crc32(out.data(), out.size()));
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(out.data()), static_cast<std::streamsize>(out.size()));
    if (!f) throw std::runtime_error("writeShard: cannot write '" + tmp.string() + "'");
  }
  std::filesystem::rename(tmp, path);
}

std::vector<BootstrapSample> readShard(const std::filesystem::path& path) {
  const auto fail = [&](const std::string& m) {
    throw std::runtime_error("readShard: '" + path.string() + "': " + m);
  };
  std::ifstream f(path, std::ios::binary);
  if (!f) fail("cannot open");
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(f)),
                                  std::istreambuf_iterator<char>());
  if (bytes.size() < 24) fail("too short");
  if (std::memcmp(bytes.data(), kShardMagic, 8) != 0) fail("bad magic, not a bootstrap shard");
  if (getU32(&bytes[8]) != kShardVersion)
    fail("version " + std::to_string(getU32(&bytes[8])) + ", expected 1");
  if (crc32(bytes.data(), bytes.size() - 4) != getU32(&bytes[bytes.size() - 4]))
    fail("checksum mismatch");
  const std::uint32_t count = getU32(&bytes[12]);
  if (getU32(&bytes[16]) != kMapSize) fail("map side is not 73");
  std::vector<BootstrapSample> samples;
  std::size_t pos = 20;
  const std::size_t end = bytes.size() - 4;
  for (std::uint32_t k = 0; k < count; ++k) {
    if (pos + 8 > end) fail("truncated sample header");
    BootstrapSample s;
    s.scene_index = getU32(&bytes[pos]);
    const std::uint32_t len = getU32(&bytes[pos + 4]);
    pos += 8;
    if (len > end - pos || sizeof(float) * kMapCells > end - pos - len) fail("truncated sample");
    s.scene = parseSocNav1(std::string_view(reinterpret_cast<const char*>(&bytes[pos]), len));
    pos += len;
    s.map.resize(kMapSize, kMapSize);
    std::memcpy(s.map.data(), &bytes[pos], sizeof(float) * kMapCells);
    pos += sizeof(float) * kMapCells;
    samples.push_back(std::move(s));
  }
  if (pos != end) fail("trailing bytes");
  return samples;
}

std::vector<BootstrapSample> readBootstrapSet(const std::filesystem::path& dir) {
  std::ifstream f(dir / "index.json");
  if (!f) throw std::runtime_error("readBootstrapSet: no index.json in '" + dir.string() + "'");
  nlohmann::json index;
  try {
    f >> index;
  } catch (const std::exception& e) {
    throw std::runtime_error("readBootstrapSet: index.json: " + std::string(e.what()));
  }
  std::vector<BootstrapSample> all;
  for (const auto& shard : index.at("shards")) {
    auto part = readShard(dir / shard.at("file").get<std::string>());
    for (auto& s : part) all.push_back(std::move(s));
  }
  return all;
}

}  // namespace sngnn2d::training
