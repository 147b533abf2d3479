// Model header and tensors: names, consistency checks, the graph geometry a model implies.
// The file format is in model_file.cpp, random initialisation in model_init.cpp.
#include "sngnn2d/model.hpp"

#include <string>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/graph.hpp"

namespace sngnn2d {
namespace {

std::string dimsToString(const std::vector<std::uint32_t>& dims) {
  std::string s = "[";
  for (std::size_t k = 0; k < dims.size(); ++k) s += (k ? ", " : "") + std::to_string(dims[k]);
  return s + "]";
}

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
  if (!isKnownGraphSchema(h.graph_schema)) {
    fail("graph_schema = " + std::to_string(h.graph_schema) + " is unknown (input width " +
         (h.gnn_widths.empty() ? std::string("none") : std::to_string(h.gnn_widths.front())) +
         "): this engine builds " + describeGraphSchema(1) + ", " + describeGraphSchema(2) +
         " and " + describeGraphSchema(3));
  }
  const int relations = numRelations(static_cast<GraphSchema>(h.graph_schema));
  if (h.num_relations != relations) {
    fail("num_relations = " + std::to_string(h.num_relations) + ", graph_schema " +
         describeGraphSchema(h.graph_schema) + " has " + std::to_string(relations));
  }
  if (h.num_bases < 1 || h.num_bases > 256)
    fail("num_bases = " + std::to_string(h.num_bases) + " is not in [1, 256]");
  if (h.gnn_widths.size() < 2 || h.gnn_widths.size() > kMaxModelLayers + 1) {
    fail("gnn_widths has " + std::to_string(h.gnn_widths.size()) + " entries; need 2 to " +
         std::to_string(kMaxModelLayers + 1));
  }
  const int features = numFeatures(static_cast<GraphSchema>(h.graph_schema));
  if (h.gnn_widths.front() != features) {
    fail("input width gnn_widths[0] = " + std::to_string(h.gnn_widths.front()) +
         " does not match graph_schema " + describeGraphSchema(h.graph_schema) + ", which needs " +
         std::to_string(features));
  }
  for (std::size_t k = 0; k < h.gnn_widths.size(); ++k) {
    if (h.gnn_widths[k] < 1 || h.gnn_widths[k] > kMaxModelWidth) {
      fail("gnn_widths[" + std::to_string(k) + "] = " + std::to_string(h.gnn_widths[k]) +
           " is not in [1, " + std::to_string(kMaxModelWidth) + "]");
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
          s.padding >= s.kernel || s.out_channels < 1 || s.out_channels > kMaxModelWidth) {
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

GraphGeometry graphGeometryOf(const ModelHeader& h) {
  GraphGeometry g;
  g.with_grid = h.kind == ModelKind::Map2D;
  if (g.with_grid) {
    g.grid_n = h.grid_n;
    g.area_m = h.area_m;
  }
  g.position_scale_m = h.position_scale_m;
  g.count_scale = h.count_scale;
  g.schema = isKnownGraphSchema(h.graph_schema) ? static_cast<GraphSchema>(h.graph_schema)
                                                : GraphSchema::Static;
  return g;
}

}  // namespace sngnn2d
