// The model file format (described at the top of model.hpp): save and load.
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>

#include "sngnn2d/base/byte_io.hpp"
#include "sngnn2d/base/file_io.hpp"
#include "sngnn2d/errors.hpp"
#include "sngnn2d/model.hpp"

namespace sngnn2d {
namespace {

constexpr char kMagic[8] = {'S', 'N', 'G', 'N', 'N', 'M', 'D', 'L'};
constexpr std::uint32_t kMaxNameLength = 128;
constexpr std::uint32_t kMaxRank = 4;
/// Largest model file read [bytes].
constexpr std::uintmax_t kMaxModelFileBytes = std::uintmax_t{1} << 31;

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
    throw ModelFileError(std::string("loadModel: header field '") + name + "' = " + quoted(value) +
                         " has the wrong type");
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
  // Optional: files written before the dynamic schema existed may lack it; they are static.
  h.graph_schema = j.contains("graph_schema") ? intField(j, "graph_schema") : kGraphSchemaVersion;
  h.num_relations = intField(j, "num_relations");
  h.num_bases = intField(j, "num_bases");
  {
    const json& widths = member(j, "gnn_widths");
    if (!widths.is_array() || widths.size() > kMaxModelLayers + 1) {
      throw ModelFileError("loadModel: header field 'gnn_widths' must be an array of at most " +
                           std::to_string(kMaxModelLayers + 1) + " integers");
    }
    for (std::size_t k = 0; k < widths.size(); ++k) {
      h.gnn_widths.push_back(static_cast<int>(
          integerIn(widths[k], "gnn_widths[" + std::to_string(k) + "]", 0, kMaxModelWidth)));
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

}  // namespace

std::uint32_t formatVersionFor(const ModelHeader& header) {
  return header.graph_schema == static_cast<int>(GraphSchema::Paper) ? 2u : 1u;
}

std::vector<std::uint8_t> saveModelToBytes(const Model& model) {
  model.check();
  ByteWriter out;
  out.raw(kMagic, sizeof kMagic);
  out.u32(formatVersionFor(model.header));
  const std::string header = headerToJson(model.header).dump();
  if (header.size() > kMaxModelHeaderBytes)
    throw ConfigError("saveModel: header of " + std::to_string(header.size()) +
                      " bytes exceeds the format's limit");
  out.str(header);
  const auto expected = Model::expectedTensors(model.header);
  out.u32(static_cast<std::uint32_t>(expected.size()));
  for (const auto& [name, dims] : expected) {
    const Tensor& t = model.tensors.at(name);
    out.str(name);
    out.u32(static_cast<std::uint32_t>(dims.size()));
    for (auto d : dims) out.u32(d);
    out.f32s(t.data);
  }
  out.crc();
  return std::move(out.bytes());
}

void saveModel(const Model& model, const std::filesystem::path& path) {
  const auto bytes = saveModelToBytes(model);
  // Atomic: training rewrites best.model on every improvement while a node may be loading it.
  try {
    writeFileAtomic(path, bytes);
  } catch (const FileError& e) {
    throw ModelFileError(std::string("saveModel: ") + e.what());
  }
}

Model loadModelFromBytes(const std::vector<std::uint8_t>& bytes) {
  if (bytes.size() < 8 + 4 + 4 + 4 + 4) {
    throw ModelFileError("loadModel: file of " + std::to_string(bytes.size()) +
                         " bytes is too short to be a model file");
  }
  if (std::memcmp(bytes.data(), kMagic, 8) != 0) {
    throw ModelFileError("loadModel: bad magic: expected \"SNGNNMDL\", this is not a model file");
  }
  using Reader = ByteReader<ModelFileError>;
  Reader body(std::span(bytes.data(), bytes.size() - 4), "loadModel: file");
  body.bytes(8, "magic");
  const std::uint32_t version = body.u32("version");
  if (version < kMinModelFormatVersion || version > kModelFormatVersion) {
    throw ModelFileError("loadModel: format version " + std::to_string(version) +
                         ", this engine reads versions " + std::to_string(kMinModelFormatVersion) +
                         " to " + std::to_string(kModelFormatVersion));
  }
  Reader tail(std::span(bytes.data() + bytes.size() - 4, 4), "loadModel: file");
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
    tensor.data = body.f32s(n, "tensor data");
    for (std::size_t k = 0; k < n; ++k) {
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
  if (version < formatVersionFor(model.header)) {
    throw ModelFileError("loadModel: format version " + std::to_string(version) +
                         " cannot hold graph_schema " +
                         describeGraphSchema(model.header.graph_schema) + ", which needs version " +
                         std::to_string(formatVersionFor(model.header)));
  }
  try {
    model.check();
  } catch (const ConfigError& e) {
    throw ModelFileError(std::string("loadModel: the file does not fit this engine: ") + e.what());
  }
  return model;
}

Model loadModel(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw ModelFileError("loadModel: '" + path.string() + "' is a directory, not a model file");
  }
  std::vector<std::uint8_t> bytes;
  try {
    bytes = readFileBytes(path, kMaxModelFileBytes);
  } catch (const FileError& e) {
    throw ModelFileError(std::string("loadModel: ") + e.what());
  }
  try {
    return loadModelFromBytes(bytes);
  } catch (const ModelFileError& e) {
    throw ModelFileError(std::string(e.what()) + " [file '" + path.string() + "']");
  }
}

}  // namespace sngnn2d