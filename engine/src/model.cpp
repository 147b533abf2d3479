// Model header, tensors, file format (described in model.hpp) and random initialisation.
#include "sngnn2d/model.hpp"

#include <array>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/graph.hpp"

namespace sngnn2d {
namespace {

constexpr char kMagic[8] = {'S', 'N', 'G', 'N', 'N', 'M', 'D', 'L'};
constexpr std::uint32_t kMaxNameLength = 128;
constexpr std::uint32_t kMaxRank = 4;
constexpr int kMaxWidth = 4096;
constexpr int kMaxLayers = 64;

using nlohmann::json;

json headerToJson(const ModelHeader& h) {
  json j;
  j["kind"] = toString(h.kind);
  j["name"] = h.name;
  j["version"] = h.version;
  j["trained"] = h.trained;
  j["seed"] = h.seed;
  j["graph_schema"] = h.graph_schema;
  j["num_relations"] = h.num_relations;
  j["num_bases"] = h.num_bases;
  j["gnn_widths"] = h.gnn_widths;
  j["hidden_activation"] = toString(h.hidden_activation);
  j["gnn_output_activation"] = toString(h.gnn_output_activation);
  j["grid_n"] = h.grid_n;
  j["area_m"] = h.area_m;
  j["deconvs"] = json::array();
  for (const DeconvSpec& d : h.deconvs) {
    j["deconvs"].push_back({{"out_channels", d.out_channels},
                            {"kernel", d.kernel},
                            {"stride", d.stride},
                            {"padding", d.padding},
                            {"activation", toString(d.activation)}});
  }
  j["position_scale_m"] = h.position_scale_m;
  j["count_scale"] = h.count_scale;
  j["metadata"] = h.metadata;
  return j;
}

/// Deepest nesting of the JSON header (it needs 3: header, deconvs, deconv).
constexpr int kMaxHeaderDepth = 8;
/// Longest rendering of a JSON value quoted in an error message [characters].
constexpr std::size_t kMaxQuotedChars = 48;

std::string quoted(const json& value) {
  std::string text = value.dump();
  if (text.size() > kMaxQuotedChars) text = text.substr(0, kMaxQuotedChars) + "...";
  return text;
}

const json& member(const json& j, const char* name) {
  if (!j.contains(name))
    throw ModelFileError(std::string("loadModel: header has no field '") + name + "'");
  return j.at(name);
}

template <typename T>
T field(const json& j, const char* name) {
  const json& value = member(j, name);
  try {
    return value.get<T>();
  } catch (const json::exception&) {
    throw ModelFileError(std::string("loadModel: header field '") + name + "' = " +
                         quoted(value) + " has the wrong type");
  }
}

/// An integer in [lo, hi]: a JSON float (1e300, 2.5) is refused, not cast (undefined for 1e300).
std::int64_t integerIn(const json& value, const std::string& name, std::int64_t lo,
                       std::int64_t hi) {
  if (!value.is_number_integer()) {
    throw ModelFileError("loadModel: header field '" + name + "' = " + quoted(value) +
                         " is not an integer");
  }
  const auto outOfRange = [&] {
    return ModelFileError("loadModel: header field '" + name + "' = " + quoted(value) +
                          " is not in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  };
  std::int64_t v = 0;
  if (value.is_number_unsigned()) {
    const std::uint64_t u = value.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(hi)) throw outOfRange();
    v = static_cast<std::int64_t>(u);
  } else {
    v = value.get<std::int64_t>();
  }
  if (v < lo || v > hi) throw outOfRange();
  return v;
}

int intField(const json& j, const char* name) {
  constexpr std::int64_t kMax = std::numeric_limits<int>::max();
  return static_cast<int>(integerIn(member(j, name), name, -kMax, kMax));
}

ModelHeader headerFromJson(const json& j) {
  if (!j.is_object()) throw ModelFileError("loadModel: header is not a JSON object");
  ModelHeader h;
  try {
    h.kind = modelKindFromString(field<std::string>(j, "kind"));
  } catch (const ConfigError& e) {
    throw ModelFileError(std::string("loadModel: header field ") + e.what());
  }
  h.name = field<std::string>(j, "name");
  h.version = field<std::string>(j, "version");
  h.trained = field<bool>(j, "trained");
  {
    const json& seed = member(j, "seed");
    if (!seed.is_number_unsigned()) {
      throw ModelFileError("loadModel: header field 'seed' = " + quoted(seed) +
                           " is not a non-negative integer");
    }
    h.seed = seed.get<std::uint64_t>();
  }
  h.graph_schema = intField(j, "graph_schema");
  h.num_relations = intField(j, "num_relations");
  h.num_bases = intField(j, "num_bases");
  {
    const json& widths = member(j, "gnn_widths");
    if (!widths.is_array() || widths.size() > kMaxLayers + 1) {
      throw ModelFileError("loadModel: header field 'gnn_widths' must be an array of at most " +
                           std::to_string(kMaxLayers + 1) + " integers");
    }
    for (std::size_t k = 0; k < widths.size(); ++k) {
      h.gnn_widths.push_back(static_cast<int>(
          integerIn(widths[k], "gnn_widths[" + std::to_string(k) + "]", 0, kMaxWidth)));
    }
  }
  try {
    h.hidden_activation = activationFromString(field<std::string>(j, "hidden_activation"));
    h.gnn_output_activation = activationFromString(field<std::string>(j, "gnn_output_activation"));
  } catch (const ConfigError& e) {
    throw ModelFileError(std::string("loadModel: ") + e.what());
  }
  h.grid_n = intField(j, "grid_n");
  h.area_m = field<double>(j, "area_m");
  const json deconvs = field<json>(j, "deconvs");
  if (!deconvs.is_array() || deconvs.size() > 8)
    throw ModelFileError("loadModel: header field 'deconvs' must be an array of at most 8");
  for (const json& d : deconvs) {
    DeconvSpec s;
    if (!d.is_object()) throw ModelFileError("loadModel: a 'deconvs' entry is not an object");
    s.out_channels = intField(d, "out_channels");
    s.kernel = intField(d, "kernel");
    s.stride = intField(d, "stride");
    s.padding = intField(d, "padding");
    try {
      s.activation = activationFromString(field<std::string>(d, "activation"));
    } catch (const ConfigError& e) {
      throw ModelFileError(std::string("loadModel: ") + e.what());
    }
    h.deconvs.push_back(s);
  }
  h.position_scale_m = field<double>(j, "position_scale_m");
  h.count_scale = field<double>(j, "count_scale");
  if (j.contains("metadata")) h.metadata = field<std::map<std::string, std::string>>(j, "metadata");
  return h;
}

// Little-endian byte reader that refuses to read past the end.
class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint32_t u32(const char* what) {
    need(4, what);
    std::uint32_t v = 0;
    for (int k = 3; k >= 0; --k) v = (v << 8) | data_[pos_ + k];
    pos_ += 4;
    return v;
  }
  const std::uint8_t* bytes(std::size_t n, const char* what) {
    need(n, what);
    const std::uint8_t* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return size_ - pos_; }

 private:
  void need(std::size_t n, const char* what) {
    if (n > size_ - pos_) {
      throw ModelFileError(std::string("loadModel: file truncated while reading ") + what +
                           " (needed " + std::to_string(n) + " bytes at offset " +
                           std::to_string(pos_) + ", " + std::to_string(size_ - pos_) + " left)");
    }
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

void putU32(std::vector<std::uint8_t>& out, std::uint32_t v) {
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<std::uint8_t>(v >> (8 * k)));
}

std::string dimsToString(const std::vector<std::uint32_t>& dims) {
  std::string s = "[";
  for (std::size_t k = 0; k < dims.size(); ++k) s += (k ? ", " : "") + std::to_string(dims[k]);
  return s + "]";
}

// splitmix64: a small, portable, well-mixed generator, so weights are the same everywhere.
struct SplitMix64 {
  std::uint64_t state;
  std::uint64_t next() {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  /// Uniform in [-bound, bound).
  float uniform(double bound) {
    const double u = static_cast<double>(next() >> 11) * 0x1.0p-53;
    return static_cast<float>((2.0 * u - 1.0) * bound);
  }
};

}  // namespace

std::string toString(ModelKind kind) {
  return kind == ModelKind::Score1D ? "1d" : "2d";
}

ModelKind modelKindFromString(const std::string& name) {
  if (name == "2d") return ModelKind::Map2D;
  if (name == "1d") return ModelKind::Score1D;
  throw ConfigError("kind = '" + name + "' is not '1d' or '2d'");
}

std::string toString(Activation a) {
  switch (a) {
    case Activation::Identity:
      return "identity";
    case Activation::Elu:
      return "elu";
    case Activation::LeakyRelu:
      return "leaky_relu";
    case Activation::Relu:
      return "relu";
    case Activation::Sigmoid:
      return "sigmoid";
    case Activation::Tanh:
      return "tanh";
  }
  return "unknown";
}

Activation activationFromString(const std::string& name) {
  for (Activation a : {Activation::Identity, Activation::Elu, Activation::LeakyRelu,
                       Activation::Relu, Activation::Sigmoid, Activation::Tanh}) {
    if (toString(a) == name) return a;
  }
  throw ConfigError("activationFromString: activation '" + name +
                    "' is not one of identity, elu, leaky_relu, relu, sigmoid, tanh");
}

int ModelHeader::outputSize() const {
  int size = grid_n;
  for (const DeconvSpec& d : deconvs) size = (size - 1) * d.stride - 2 * d.padding + d.kernel;
  return size;
}

std::vector<std::pair<std::string, std::vector<std::uint32_t>>> Model::expectedTensors(
    const ModelHeader& h) {
  std::vector<std::pair<std::string, std::vector<std::uint32_t>>> out;
  const auto u = [](int v) { return static_cast<std::uint32_t>(v); };
  for (std::size_t l = 0; l + 1 < h.gnn_widths.size(); ++l) {
    const std::string p = "gnn." + std::to_string(l) + ".";
    const auto in = u(h.gnn_widths[l]), out_w = u(h.gnn_widths[l + 1]);
    out.push_back({p + "basis", {u(h.num_bases), in, out_w}});
    out.push_back({p + "coeff", {u(h.num_relations), u(h.num_bases)}});
    out.push_back({p + "self", {in, out_w}});
    out.push_back({p + "bias", {out_w}});
  }
  int channels = h.gnn_widths.empty() ? 0 : h.gnn_widths.back();
  for (std::size_t d = 0; d < h.deconvs.size(); ++d) {
    const std::string p = "deconv." + std::to_string(d) + ".";
    const DeconvSpec& s = h.deconvs[d];
    out.push_back({p + "weight", {u(channels), u(s.out_channels), u(s.kernel), u(s.kernel)}});
    out.push_back({p + "bias", {u(s.out_channels)}});
    channels = s.out_channels;
  }
  return out;
}

void Model::check() const {
  const ModelHeader& h = header;
  const auto fail = [](const std::string& m) { throw ConfigError("Model::check: " + m); };
  if (h.kind != ModelKind::Score1D && h.kind != ModelKind::Map2D)
    fail("kind = " + std::to_string(static_cast<int>(h.kind)) + " is not a ModelKind");
  if (h.graph_schema != kGraphSchemaVersion) {
    fail("graph_schema = " + std::to_string(h.graph_schema) + ", this engine builds schema " +
         std::to_string(kGraphSchemaVersion));
  }
  if (h.num_relations != kNumRelations) {
    fail("num_relations = " + std::to_string(h.num_relations) + ", this engine has " +
         std::to_string(kNumRelations));
  }
  if (h.num_bases < 1 || h.num_bases > 256)
    fail("num_bases = " + std::to_string(h.num_bases) + " is not in [1, 256]");
  if (h.gnn_widths.size() < 2 || h.gnn_widths.size() > kMaxLayers + 1) {
    fail("gnn_widths has " + std::to_string(h.gnn_widths.size()) + " entries; need 2 to " +
         std::to_string(kMaxLayers + 1));
  }
  if (h.gnn_widths.front() != kNumFeatures) {
    fail("gnn_widths[0] = " + std::to_string(h.gnn_widths.front()) + ", the graph has " +
         std::to_string(kNumFeatures) + " features");
  }
  for (std::size_t k = 0; k < h.gnn_widths.size(); ++k) {
    if (h.gnn_widths[k] < 1 || h.gnn_widths[k] > kMaxWidth) {
      fail("gnn_widths[" + std::to_string(k) + "] = " + std::to_string(h.gnn_widths[k]) +
           " is not in [1, " + std::to_string(kMaxWidth) + "]");
    }
  }
  if (!(std::isfinite(h.position_scale_m) && h.position_scale_m > 0) ||
      !(std::isfinite(h.count_scale) && h.count_scale > 0)) {
    fail("position_scale_m and count_scale must be finite and positive");
  }
  if (h.kind == ModelKind::Score1D) {
    if (h.gnn_widths.back() != 1)
      fail("a 1d model's last width must be 1, not " + std::to_string(h.gnn_widths.back()));
    if (!h.deconvs.empty()) fail("a 1d model has no deconvolutions");
  } else {
    if (h.grid_n < 2 || h.grid_n > 256)
      fail("grid_n = " + std::to_string(h.grid_n) + " is not in [2, 256]");
    if (!(std::isfinite(h.area_m) && h.area_m > 0 && h.area_m < 1000))
      fail("area_m = " + std::to_string(h.area_m) + " is not in (0, 1000)");
    if (h.deconvs.empty()) fail("a 2d model needs at least one deconvolution");
    int size = h.grid_n;
    for (std::size_t d = 0; d < h.deconvs.size(); ++d) {
      const DeconvSpec& s = h.deconvs[d];
      if (s.kernel < 1 || s.kernel > 15 || s.stride < 1 || s.stride > 8 || s.padding < 0 ||
          s.padding >= s.kernel || s.out_channels < 1 || s.out_channels > kMaxWidth) {
        fail("deconvs[" + std::to_string(d) + "] has an unusable kernel/stride/padding/channels");
      }
      size = (size - 1) * s.stride - 2 * s.padding + s.kernel;
      if (size < 1 || size > 4096)
        fail("deconvs[" + std::to_string(d) + "] gives an output of side " + std::to_string(size));
    }
    if (h.deconvs.back().out_channels != 1)
      fail("the last deconvolution must have 1 output channel");
    if (h.deconvs.back().activation != Activation::Sigmoid) {
      fail("the last deconvolution's activation is " + toString(h.deconvs.back().activation) +
           ", not sigmoid: its map would leave [0, 1] (docs/conventions.md)");
    }
    if (h.outputSize() != kMapSize) {
      fail("output side = " + std::to_string(h.outputSize()) + ", the map has " +
           std::to_string(kMapSize));
    }
  }
  const auto expected = expectedTensors(h);
  for (const auto& [name, dims] : expected) {
    const auto it = tensors.find(name);
    if (it == tensors.end()) fail("tensor '" + name + "' " + dimsToString(dims) + " is missing");
    if (it->second.dims != dims) {
      fail("tensor '" + name + "' has shape " + dimsToString(it->second.dims) + ", expected " +
           dimsToString(dims));
    }
    std::size_t n = 1;
    for (auto d : dims) n *= d;
    if (it->second.data.size() != n)
      fail("tensor '" + name + "' holds " + std::to_string(it->second.data.size()) +
           " values, expected " + std::to_string(n));
  }
  if (tensors.size() != expected.size()) {
    for (const auto& [name, t] : tensors) {
      bool known = false;
      for (const auto& e : expected) known = known || e.first == name;
      if (!known) fail("unexpected tensor '" + name + "'");
    }
  }
}

const Tensor& Model::tensor(const std::string& name) const {
  const auto it = tensors.find(name);
  if (it == tensors.end()) throw ConfigError("Model::tensor: no tensor '" + name + "'");
  return it->second;
}

Model initRandomModel(const ArchitectureOptions& arch, std::uint64_t seed) {
  Model m;
  ModelHeader& h = m.header;
  h.kind = arch.kind;
  h.name = arch.kind == ModelKind::Score1D ? "sngnn1d" : "sngnn2d";
  h.version = "untrained-seed-" + std::to_string(seed);
  h.trained = false;
  h.seed = seed;
  h.num_relations = kNumRelations;
  h.num_bases = arch.num_bases;
  h.gnn_widths.push_back(kNumFeatures);
  for (int w : arch.hidden_widths) h.gnn_widths.push_back(w);
  h.hidden_activation = arch.hidden_activation;
  if (arch.kind == ModelKind::Score1D) {
    h.gnn_widths.push_back(1);
    h.gnn_output_activation = Activation::Sigmoid;
    h.grid_n = 0;
    h.area_m = 0.0;
  } else {
    h.gnn_widths.push_back(arch.gnn_out_channels);
    h.gnn_output_activation = arch.gnn_output_activation;
    h.deconvs = {DeconvSpec{arch.deconv1_channels, 5, 2, 1, arch.hidden_activation},
                 DeconvSpec{1, 3, 2, 1, Activation::Sigmoid}};
  }
  h.metadata["note"] = "random initial weights; not trained";

  SplitMix64 rng{seed};
  // Glorot-uniform basis and self weights. Each node sums a self term and a few relation means,
  // so the coefficients are scaled to keep the layer's output variance of order one.
  for (std::size_t l = 0; l + 1 < h.gnn_widths.size(); ++l) {
    const int in = h.gnn_widths[l], out = h.gnn_widths[l + 1];
    const double glorot = std::sqrt(6.0 / (in + out));
    const std::string p = "gnn." + std::to_string(l) + ".";
    const auto u = [](int v) { return static_cast<std::uint32_t>(v); };
    Tensor basis{{u(h.num_bases), u(in), u(out)}, {}};
    basis.data.resize(static_cast<std::size_t>(h.num_bases) * in * out);
    for (float& v : basis.data) v = rng.uniform(glorot);
    Tensor coeff{{u(h.num_relations), u(h.num_bases)}, {}};
    coeff.data.resize(static_cast<std::size_t>(h.num_relations) * h.num_bases);
    for (float& v : coeff.data) v = rng.uniform(std::sqrt(3.0 / h.num_bases) * 0.5);
    Tensor self{{u(in), u(out)}, {}};
    self.data.resize(static_cast<std::size_t>(in) * out);
    for (float& v : self.data) v = rng.uniform(glorot * 0.5);
    m.tensors[p + "basis"] = std::move(basis);
    m.tensors[p + "coeff"] = std::move(coeff);
    m.tensors[p + "self"] = std::move(self);
    m.tensors[p + "bias"] = Tensor{{u(out)}, std::vector<float>(out, 0.0f)};
  }
  int channels = h.gnn_widths.back();
  for (std::size_t d = 0; d < h.deconvs.size(); ++d) {
    const DeconvSpec& s = h.deconvs[d];
    const std::string p = "deconv." + std::to_string(d) + ".";
    // Each output pixel sums about Cin * (k / stride)^2 terms.
    const double fan = channels * (static_cast<double>(s.kernel) / s.stride) *
                       (static_cast<double>(s.kernel) / s.stride);
    Tensor w{{static_cast<std::uint32_t>(channels), static_cast<std::uint32_t>(s.out_channels),
              static_cast<std::uint32_t>(s.kernel), static_cast<std::uint32_t>(s.kernel)},
             {}};
    w.data.resize(static_cast<std::size_t>(channels) * s.out_channels * s.kernel * s.kernel);
    for (float& v : w.data) v = rng.uniform(std::sqrt(3.0 / fan));
    m.tensors[p + "weight"] = std::move(w);
    m.tensors[p + "bias"] = Tensor{{static_cast<std::uint32_t>(s.out_channels)},
                                   std::vector<float>(s.out_channels, 0.0f)};
    channels = s.out_channels;
  }
  m.check();
  return m;
}

std::vector<std::uint8_t> saveModelToBytes(const Model& model) {
  model.check();
  std::vector<std::uint8_t> out(kMagic, kMagic + 8);
  putU32(out, kModelFormatVersion);
  const std::string header = headerToJson(model.header).dump();
  if (header.size() > kMaxModelHeaderBytes)
    throw ConfigError("saveModel: header of " + std::to_string(header.size()) +
                      " bytes exceeds the format's limit");
  putU32(out, static_cast<std::uint32_t>(header.size()));
  out.insert(out.end(), header.begin(), header.end());
  const auto expected = Model::expectedTensors(model.header);
  putU32(out, static_cast<std::uint32_t>(expected.size()));
  for (const auto& [name, dims] : expected) {
    const Tensor& t = model.tensors.at(name);
    putU32(out, static_cast<std::uint32_t>(name.size()));
    out.insert(out.end(), name.begin(), name.end());
    putU32(out, static_cast<std::uint32_t>(dims.size()));
    for (auto d : dims) putU32(out, d);
    for (float v : t.data) {
      std::uint32_t bits;
      std::memcpy(&bits, &v, 4);
      putU32(out, bits);
    }
  }
  putU32(out, crc32(out.data(), out.size()));
  return out;
}

void saveModel(const Model& model, const std::filesystem::path& path) {
  const auto bytes = saveModelToBytes(model);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw ModelFileError("saveModel: cannot open '" + path.string() + "' for writing");
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!f) throw ModelFileError("saveModel: writing '" + path.string() + "' failed");
}

Model loadModelFromBytes(const std::vector<std::uint8_t>& bytes) {
  if (bytes.size() < 8 + 4 + 4 + 4 + 4) {
    throw ModelFileError("loadModel: file of " + std::to_string(bytes.size()) +
                         " bytes is too short to be a model file");
  }
  if (std::memcmp(bytes.data(), kMagic, 8) != 0) {
    throw ModelFileError("loadModel: bad magic: expected \"SNGNNMDL\", this is not a model file");
  }
  Reader body(bytes.data(), bytes.size() - 4);
  body.bytes(8, "magic");
  const std::uint32_t version = body.u32("version");
  if (version != kModelFormatVersion) {
    throw ModelFileError("loadModel: format version " + std::to_string(version) +
                         ", this engine reads version " + std::to_string(kModelFormatVersion));
  }
  Reader tail(bytes.data() + bytes.size() - 4, 4);
  const std::uint32_t stored_crc = tail.u32("checksum");
  const std::uint32_t actual_crc = crc32(bytes.data(), bytes.size() - 4);
  const std::uint32_t header_len = body.u32("header length");
  if (header_len > kMaxModelHeaderBytes) {
    throw ModelFileError("loadModel: header length " + std::to_string(header_len) +
                         " exceeds the limit of " + std::to_string(kMaxModelHeaderBytes));
  }
  const std::uint8_t* header_bytes = body.bytes(header_len, "header");
  if (stored_crc != actual_crc) {
    throw ModelFileError("loadModel: checksum mismatch (file says " + std::to_string(stored_crc) +
                         ", content gives " + std::to_string(actual_crc) +
                         "): the file is corrupt or truncated");
  }
  Model model;
  try {
    // Depth checked while parsing: a header of 30 000 nested arrays would overflow the stack in
    // the recursive copies and dumps that follow.
    const json::parser_callback_t limit_depth = [](int depth, json::parse_event_t, json&) {
      if (depth > kMaxHeaderDepth) {
        throw ModelFileError("loadModel: header JSON nests deeper than " +
                             std::to_string(kMaxHeaderDepth) + " levels");
      }
      return true;
    };
    model.header =
        headerFromJson(json::parse(header_bytes, header_bytes + header_len, limit_depth));
  } catch (const json::exception& e) {
    throw ModelFileError(std::string("loadModel: header is not valid JSON: ") + e.what());
  }
  const std::uint32_t count = body.u32("tensor count");
  if (count > kMaxModelTensors) {
    throw ModelFileError("loadModel: tensor count " + std::to_string(count) +
                         " exceeds the limit of " + std::to_string(kMaxModelTensors));
  }
  for (std::uint32_t t = 0; t < count; ++t) {
    const std::uint32_t name_len = body.u32("tensor name length");
    if (name_len == 0 || name_len > kMaxNameLength) {
      throw ModelFileError("loadModel: tensor " + std::to_string(t) + " name length " +
                           std::to_string(name_len) + " is not in [1, " +
                           std::to_string(kMaxNameLength) + "]");
    }
    const std::uint8_t* name_bytes = body.bytes(name_len, "tensor name");
    std::string name(reinterpret_cast<const char*>(name_bytes), name_len);
    const std::uint32_t rank = body.u32("tensor rank");
    if (rank == 0 || rank > kMaxRank) {
      throw ModelFileError("loadModel: tensor '" + name + "' rank " + std::to_string(rank) +
                           " is not in [1, 4]");
    }
    Tensor tensor;
    std::uint64_t n = 1;
    for (std::uint32_t k = 0; k < rank; ++k) {
      tensor.dims.push_back(body.u32("tensor dims"));
      n *= tensor.dims.back();
      if (n > kMaxTensorElements) {
        throw ModelFileError("loadModel: tensor '" + name + "' has more than " +
                             std::to_string(kMaxTensorElements) + " elements");
      }
    }
    const std::uint8_t* data = body.bytes(static_cast<std::size_t>(n) * 4, "tensor data");
    tensor.data.resize(static_cast<std::size_t>(n));
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint32_t bits = static_cast<std::uint32_t>(data[4 * k]) |
                                 static_cast<std::uint32_t>(data[4 * k + 1]) << 8 |
                                 static_cast<std::uint32_t>(data[4 * k + 2]) << 16 |
                                 static_cast<std::uint32_t>(data[4 * k + 3]) << 24;
      std::memcpy(&tensor.data[k], &bits, 4);
      if (!std::isfinite(tensor.data[k])) {
        throw ModelFileError("loadModel: tensor '" + name + "' holds a non-finite value at " +
                             std::to_string(k));
      }
    }
    if (!model.tensors.emplace(name, std::move(tensor)).second) {
      throw ModelFileError("loadModel: tensor '" + name + "' appears twice");
    }
  }
  if (body.remaining() != 0) {
    throw ModelFileError("loadModel: " + std::to_string(body.remaining()) +
                         " unexpected bytes after the last tensor");
  }
  try {
    model.check();
  } catch (const ConfigError& e) {
    throw ModelFileError(std::string("loadModel: the file does not fit this engine: ") + e.what());
  }
  return model;
}

GraphGeometry graphGeometryOf(const ModelHeader& h) {
  GraphGeometry g;
  g.with_grid = h.kind == ModelKind::Map2D;
  if (g.with_grid) {
    g.grid_n = h.grid_n;
    g.area_m = h.area_m;
  }
  g.position_scale_m = h.position_scale_m;
  g.count_scale = h.count_scale;
  return g;
}

Model loadModel(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw ModelFileError("loadModel: '" + path.string() + "' is a directory, not a model file");
  }
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    const int error = errno;  // what the failed open said (no such file, permission denied, ...)
    throw ModelFileError("loadModel: cannot open '" + path.string() + "': " +
                         std::generic_category().message(error));
  }
  f.seekg(0, std::ios::end);
  const auto size = static_cast<std::streamoff>(f.tellg());
  if (size < 0 || size > static_cast<std::streamoff>(1) << 31) {
    throw ModelFileError("loadModel: '" + path.string() + "' is not a readable file of sane size");
  }
  f.seekg(0);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  f.read(reinterpret_cast<char*>(bytes.data()), size);
  if (!f) throw ModelFileError("loadModel: reading '" + path.string() + "' failed");
  try {
    return loadModelFromBytes(bytes);
  } catch (const ModelFileError& e) {
    throw ModelFileError(std::string(e.what()) + " [file '" + path.string() + "']");
  }
}

}  // namespace sngnn2d
