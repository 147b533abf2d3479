// The trainable network (see network.hpp).
#include "sngnn2d/training/network.hpp"

#include <algorithm>
#include <type_traits>

#include "sngnn2d/errors.hpp"

namespace sngnn2d::training {
namespace {

bool sameArchitecture(const ModelHeader& a, const ModelHeader& b) {
  return a.kind == b.kind && a.graph_schema == b.graph_schema &&
         a.num_relations == b.num_relations && a.num_bases == b.num_bases &&
         a.gnn_widths == b.gnn_widths && a.hidden_activation == b.hidden_activation &&
         a.gnn_output_activation == b.gnn_output_activation && a.grid_n == b.grid_n &&
         a.area_m == b.area_m && a.deconvs == b.deconvs &&
         a.position_scale_m == b.position_scale_m && a.count_scale == b.count_scale;
}

std::size_t roundUp16(std::size_t n) {
  return (n + 15) / 16 * 16;
}

}  // namespace

// ---- ParameterLayout ------------------------------------------------------------------------

ParameterLayout::ParameterLayout(const ModelHeader& header) {
  // Validate the architecture exactly as the engine would: a zero model of the implied shapes.
  Model probe;
  probe.header = header;
  const auto expected = Model::expectedTensors(header);
  for (const auto& [name, dims] : expected) {
    std::size_t n = 1;
    for (auto d : dims) n *= d;
    probe.tensors[name] = Tensor{dims, std::vector<float>(n, 0.0f)};
  }
  try {
    probe.check();
  } catch (const ConfigError& e) {
    throw ConfigError(std::string("ParameterLayout: ") + e.what());
  }
  num_relations_ = header.num_relations;
  num_bases_ = header.num_bases;
  std::size_t offset = 0;
  for (const auto& [name, dims] : expected) {
    TensorSlot slot;
    slot.name = name;
    slot.dims = dims;
    slot.offset = offset;
    slot.size = 1;
    for (auto d : dims) slot.size *= d;
    slot.is_bias = name.size() >= 5 && name.compare(name.size() - 5, 5, ".bias") == 0;
    offset += slot.size;
    tensors_.push_back(std::move(slot));
  }
  num_parameters_ = offset;

  std::size_t expanded = 0;
  const std::size_t layers = header.gnn_widths.size() - 1;
  for (std::size_t l = 0; l < layers; ++l) {
    RgcnSlots s;
    s.in = header.gnn_widths[l];
    s.out = header.gnn_widths[l + 1];
    s.activation = l + 1 == layers ? header.gnn_output_activation : header.hidden_activation;
    const std::string p = "gnn." + std::to_string(l) + ".";
    s.basis = tensor(p + "basis").offset;
    s.coeff = tensor(p + "coeff").offset;
    s.self = tensor(p + "self").offset;
    s.bias = tensor(p + "bias").offset;
    const std::size_t io = static_cast<std::size_t>(s.in) * s.out;
    s.d_relations = expanded;
    expanded += static_cast<std::size_t>(num_relations_) * io;
    s.d_self = expanded;
    expanded += io;
    s.d_bias = expanded;
    expanded += s.out;
    rgcn_.push_back(s);
  }
  int channels = header.gnn_widths.back();
  for (std::size_t d = 0; d < header.deconvs.size(); ++d) {
    DeconvSlots s;
    s.in_channels = channels;
    s.spec = header.deconvs[d];
    const std::string p = "deconv." + std::to_string(d) + ".";
    s.weight = tensor(p + "weight").offset;
    s.bias = tensor(p + "bias").offset;
    s.d_weight = expanded;
    expanded +=
        static_cast<std::size_t>(channels) * s.spec.kernel * s.spec.kernel * s.spec.out_channels;
    s.d_bias = expanded;
    expanded += s.spec.out_channels;
    deconvs_.push_back(s);
    channels = s.spec.out_channels;
  }
  num_expanded_ = roundUp16(expanded);
}

const TensorSlot& ParameterLayout::tensor(const std::string& name) const {
  for (const TensorSlot& s : tensors_)
    if (s.name == name) return s;
  throw ConfigError("ParameterLayout::tensor: no tensor '" + name + "'");
}

std::vector<std::uint8_t> ParameterLayout::decayMask(bool decay_biases) const {
  std::vector<std::uint8_t> mask(num_parameters_, 1);
  if (decay_biases) return mask;
  for (const TensorSlot& s : tensors_) {
    if (s.is_bias) std::fill_n(mask.begin() + static_cast<std::ptrdiff_t>(s.offset), s.size, 0);
  }
  return mask;
}

// ---- Network --------------------------------------------------------------------------------

template <typename T>
Network<T>::Network(const Model& model) {
  try {
    model.check();
  } catch (const ConfigError& e) {
    throw ConfigError(std::string("Network: ") + e.what());
  }
  header_ = model.header;
  layout_ = ParameterLayout(header_);
  params_.resize(layout_.numParameters());
  for (const TensorSlot& s : layout_.tensors()) {
    const Tensor& t = model.tensor(s.name);
    std::transform(t.data.begin(), t.data.end(),
                   params_.begin() + static_cast<std::ptrdiff_t>(s.offset),
                   [](float v) { return static_cast<T>(v); });
  }
  max_width_ = *std::max_element(header_.gnn_widths.begin(), header_.gnn_widths.end());
  int size = header_.grid_n, channels = header_.gnn_widths.back();
  max_image_values_ = 0;
  for (const DeconvSlots& s : layout_.deconvs()) {
    size = (size - 1) * s.spec.stride - 2 * s.spec.padding + s.spec.kernel;
    channels = s.spec.out_channels;
    max_image_values_ =
        std::max(max_image_values_, static_cast<std::size_t>(size) * size * channels);
  }
  rgcn_.resize(layout_.rgcn().size());
  deconv_.resize(layout_.deconvs().size());
  refresh();
}

template <typename T>
Model Network<T>::toModel() const {
  Model m;
  m.header = header_;
  for (const TensorSlot& s : layout_.tensors()) {
    Tensor t;
    t.dims = s.dims;
    t.data.resize(s.size);
    std::transform(params_.begin() + static_cast<std::ptrdiff_t>(s.offset),
                   params_.begin() + static_cast<std::ptrdiff_t>(s.offset + s.size), t.data.begin(),
                   [](T v) { return static_cast<float>(v); });
    m.tensors[s.name] = std::move(t);
  }
  return m;
}

template <typename T>
void Network<T>::setHeader(const ModelHeader& header) {
  if (!sameArchitecture(header, header_)) {
    throw ConfigError("Network::setHeader: the new header describes another architecture");
  }
  header_ = header;
}

template <typename T>
void Network<T>::refresh() {
  const int nr = layout_.numRelations(), nb = layout_.numBases();
  for (std::size_t l = 0; l < rgcn_.size(); ++l) {
    const RgcnSlots& s = layout_.rgcn()[l];
    rgcn_[l].compose(s.in, s.out, nr, nb, params_.data() + s.basis, params_.data() + s.coeff,
                     params_.data() + s.self, params_.data() + s.bias, s.activation);
  }
  for (std::size_t d = 0; d < deconv_.size(); ++d) {
    const DeconvSlots& s = layout_.deconvs()[d];
    deconv_[d].pack(s.in_channels, s.spec, params_.data() + s.weight, params_.data() + s.bias);
  }
}

template <typename T>
void Network<T>::checkSample(const Sample& sample, const char* where) const {
  const auto fail = [&](const std::string& m) { throw ConfigError(std::string(where) + ": " + m); };
  if (!sample.graph) fail("the sample has no graph");
  const Graph& g = *sample.graph;
  const bool is2d = header_.kind == ModelKind::Map2D;
  if (is2d && g.grid_n != header_.grid_n) {
    fail("graph grid_n = " + std::to_string(g.grid_n) + ", the model's is " +
         std::to_string(header_.grid_n));
  }
  if (!is2d && g.grid_n != 0) fail("a 1d model needs a graph without grid (grid_n = 0)");
  if (static_cast<int>(g.schema) != header_.graph_schema ||
      g.num_features != header_.gnn_widths.front()) {
    fail("graph of schema " + describeGraphSchema(static_cast<int>(g.schema)) + " with " +
         std::to_string(g.num_features) + " features per node; the model expects schema " +
         describeGraphSchema(header_.graph_schema));
  }
  if (g.num_nodes < 1 ||
      g.features.size() != static_cast<std::size_t>(g.num_nodes) * g.num_features) {
    fail("graph has " + std::to_string(g.features.size()) + " feature values for " +
         std::to_string(g.num_nodes) + " nodes");
  }
  if (g.room_node < 0 || g.room_node >= g.num_nodes) {
    fail("graph room_node = " + std::to_string(g.room_node) + " is not a node");
  }
  if (is2d && g.num_nodes < g.grid_n * g.grid_n) fail("graph has fewer nodes than its grid");
}

template <typename T>
void Network<T>::forward(const Graph& g, Workspace<T>& ws) const {
  checkSample(Sample{&g, nullptr, 0.0f}, "Network::forward");
  const int nodes = g.num_nodes;
  ws.num_nodes_ = nodes;
  ws.widths_ = header_.gnn_widths;
  ws.acts_.resize(rgcn_.size());
  ws.images_.resize(deconv_.size());
  const T* h_data = nullptr;
  if constexpr (std::is_same_v<T, float>) {
    h_data = g.features.data();
  } else {
    ws.features_.resize(g.features.size());
    std::transform(g.features.begin(), g.features.end(), ws.features_.begin(),
                   [](float v) { return static_cast<T>(v); });
    h_data = ws.features_.data();
  }
  int h_cols = g.num_features;
  for (std::size_t l = 0; l < rgcn_.size(); ++l) {
    const RgcnWeights<T>& w = rgcn_[l];
    MatrixMap<T> out = viewOf(ws.acts_[l], nodes, w.out);
    forwardRgcn(g, w, ConstMatrixMap<T>(h_data, nodes, h_cols), out, ws.rgcn_, path_);
    h_data = out.data();
    h_cols = w.out;
  }
  if (header_.kind != ModelKind::Map2D) {
    ws.score_ = h_data[static_cast<std::size_t>(g.room_node) * h_cols];
    ws.map_pixels_ = 0;
    ws.map_channels_ = 0;
    return;
  }
  // The grid nodes come first in row-major (i, j): their rows are the HWC image.
  int size = header_.grid_n;
  const T* image = h_data;
  int channels = h_cols;
  for (std::size_t d = 0; d < deconv_.size(); ++d) {
    const DeconvWeights<T>& w = deconv_[d];
    const int osize = w.outputSize(size);
    MatrixMap<T> out =
        viewOf(ws.images_[d], static_cast<Eigen::Index>(osize) * osize, w.out_channels);
    forwardDeconv(w, size,
                  ConstMatrixMap<T>(image, static_cast<Eigen::Index>(size) * size, channels), out,
                  ws.deconv_);
    image = out.data();
    channels = w.out_channels;
    size = osize;
  }
  ws.map_pixels_ = static_cast<Eigen::Index>(size) * size;
  ws.map_channels_ = channels;
  ws.score_ = 0;
}

template <typename T>
T Network<T>::loss(const Sample& sample, Workspace<T>& ws) const {
  checkSample(sample, "Network::loss");
  if (header_.kind == ModelKind::Map2D && !sample.target_map) {
    throw ConfigError("Network::loss: a 2d sample needs target_map");
  }
  forward(*sample.graph, ws);
  if (header_.kind == ModelKind::Map2D) {
    const ConstMatrixMap<T> y = ws.map();
    return mseLoss<T>(y.data(), sample.target_map, static_cast<std::size_t>(y.size()), nullptr);
  }
  const T d = ws.score_ - static_cast<T>(sample.target_score);
  return d * d;
}

template <typename T>
T Network<T>::lossAndGradient(const Sample& sample, Workspace<T>& ws, T* expanded) const {
  checkSample(sample, "Network::lossAndGradient");
  if (header_.kind == ModelKind::Map2D && !sample.target_map) {
    throw ConfigError("Network::lossAndGradient: a 2d sample needs target_map");
  }
  forward(*sample.graph, ws);
  T value = 0;
  if (header_.kind == ModelKind::Map2D) {
    const ConstMatrixMap<T> y = ws.map();
    const std::size_t n = static_cast<std::size_t>(y.size());
    if (ws.image_grad_a_.size() < max_image_values_) ws.image_grad_a_.resize(max_image_values_);
    if (ws.image_grad_b_.size() < max_image_values_) ws.image_grad_b_.resize(max_image_values_);
    value = mseLoss<T>(y.data(), sample.target_map, n, ws.image_grad_a_.data());
  } else {
    const T d = ws.score_ - static_cast<T>(sample.target_score);
    value = d * d;
    ws.d_score_ = T(2) * d;
  }
  backward(*sample.graph, ws, expanded);
  return value;
}

template <typename T>
void Network<T>::backward(const Graph& g, Workspace<T>& ws, T* expanded) const {
  const int nodes = ws.num_nodes_;
  const std::size_t layers = rgcn_.size();
  const std::size_t node_values = static_cast<std::size_t>(nodes) * max_width_;
  if (ws.grad_a_.size() < node_values) ws.grad_a_.resize(node_values);
  if (ws.grad_b_.size() < node_values) ws.grad_b_.resize(node_values);
  T* d_y = ws.grad_a_.data();
  T* d_other = ws.grad_b_.data();
  const int last_width = rgcn_.back().out;
  MatrixMap<T> d_last(d_y, nodes, last_width);
  d_last.setZero();

  if (header_.kind == ModelKind::Map2D) {
    // image_grad_a_ holds dL/d map (set by lossAndGradient). sizes[d] is deconv d's input side.
    std::vector<int> sizes(deconv_.size() + 1, header_.grid_n);
    for (std::size_t d = 0; d < deconv_.size(); ++d) sizes[d + 1] = deconv_[d].outputSize(sizes[d]);
    T* d_image = ws.image_grad_a_.data();
    T* d_image_other = ws.image_grad_b_.data();
    for (std::size_t d = deconv_.size(); d-- > 0;) {
      const DeconvWeights<T>& w = deconv_[d];
      const int size = sizes[d];
      const int osize = sizes[d + 1];
      const Eigen::Index in_pixels = static_cast<Eigen::Index>(size) * size;
      const Eigen::Index out_pixels = static_cast<Eigen::Index>(osize) * osize;
      const T* in = d == 0 ? ws.acts_[layers - 1].data() : ws.images_[d - 1].data();
      // The first deconvolution's input gradient lands in the grid rows of the last R-GCN
      // layer's output gradient (the reshape's adjoint); the other rows stay zero.
      T* d_in = d == 0 ? d_y : d_image_other;
      const DeconvSlots& s = layout_.deconvs()[d];
      backwardDeconv(w, size, ConstMatrixMap<T>(in, in_pixels, w.in_channels),
                     ConstMatrixMap<T>(ws.images_[d].data(), out_pixels, w.out_channels),
                     MatrixMap<T>(d_image, out_pixels, w.out_channels), d_in, expanded + s.d_weight,
                     expanded + s.d_bias, ws.deconv_);
      std::swap(d_image, d_image_other);
    }
  } else {
    d_last(g.room_node, 0) = ws.d_score_;
  }

  for (std::size_t l = layers; l-- > 0;) {
    const RgcnWeights<T>& w = rgcn_[l];
    const RgcnSlots& s = layout_.rgcn()[l];
    const T* h = nullptr;
    if (l > 0) {
      h = ws.acts_[l - 1].data();
    } else if constexpr (std::is_same_v<T, float>) {
      h = g.features.data();
    } else {
      h = ws.features_.data();
    }
    RgcnGradients<T> grads{expanded + s.d_relations, expanded + s.d_self, expanded + s.d_bias};
    backwardRgcn(g, w, ConstMatrixMap<T>(h, nodes, w.in),
                 ConstMatrixMap<T>(ws.acts_[l].data(), nodes, w.out),
                 MatrixMap<T>(d_y, nodes, w.out), l > 0 ? d_other : nullptr, grads, ws.rgcn_,
                 path_);
    std::swap(d_y, d_other);
  }
}

template <typename T>
void Network<T>::projectGradient(const T* expanded, T* grad) const {
  std::fill(grad, grad + params_.size(), T(0));
  const int nr = layout_.numRelations(), nb = layout_.numBases();
  for (const RgcnSlots& s : layout_.rgcn()) {
    const std::size_t io = static_cast<std::size_t>(s.in) * s.out;
    std::copy(expanded + s.d_self, expanded + s.d_self + io, grad + s.self);
    std::copy(expanded + s.d_bias, expanded + s.d_bias + s.out, grad + s.bias);
    backwardBasis(nr, nb, s.in, s.out, params_.data() + s.basis, params_.data() + s.coeff,
                  expanded + s.d_relations, grad + s.basis, grad + s.coeff);
  }
  for (std::size_t d = 0; d < deconv_.size(); ++d) {
    const DeconvSlots& s = layout_.deconvs()[d];
    deconv_[d].unpackGradient(expanded + s.d_weight, grad + s.weight);
    std::copy(expanded + s.d_bias, expanded + s.d_bias + s.spec.out_channels, grad + s.bias);
  }
}

template class Network<float>;
template class Network<double>;

}  // namespace sngnn2d::training
