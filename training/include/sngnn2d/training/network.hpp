// A trainable SNGNN network: the model's parameters in model-file form in one flat vector, the
// forward pass with saved activations, the loss, and the backward pass.
//
//   sngnn2d::training::Network<float> net(sngnn2d::initRandomModel(arch, seed));
//   sngnn2d::training::Workspace<float> ws;
//   std::vector<float> expanded(net.layout().numExpanded(), 0.0f);
//   const float loss = net.lossAndGradient({&graph, target_map}, ws, expanded.data());
//   std::vector<float> grad(net.numParameters());
//   net.projectGradient(expanded.data(), grad.data());   // dL/d parameters, model-file form
//   sngnn2d::saveModel(net.toModel(), "out.model");       // runs in sngnn2d::Engine unchanged
//
// ## Parameters
// parameters() holds every tensor of Model::expectedTensors(header), in that order, each
// row-major as in the model file (gnn.<l>.basis [B, in, out], gnn.<l>.coeff [R, B], gnn.<l>.self
// [in, out], gnn.<l>.bias [out], deconv.<d>.weight [Cin, Cout, k, k], deconv.<d>.bias [Cout]).
//
// ## Expanded gradient
// lossAndGradient() accumulates the gradient in an "expanded" form that is linear in the
// per-sample work and cheap to sum over a batch: per R-GCN layer dL/dW_r for every relation
// (R x in x out), dL/dW_0 and dL/db; per deconvolution dL/dW in the engine's packed layout
// (Cin x k^2 Cout) and dL/db. projectGradient() turns a (summed) expanded gradient into the
// model-file form (the basis decomposition's backward, the PyTorch weight layout) once per batch.
//
// ## What is computed (docs/conventions.md)
// 2d: R-GCN layers on the whole graph; the first grid_n^2 rows of the last layer's output are
// the grid image (HWC, row-major (i, j)); the transposed convolutions map it to the
// outputSize()^2 map; loss = mean over the map's cells of (y - t)^2.
// 1d: R-GCN layers; the output is the last layer's value at Graph::room_node; loss = (y - t)^2.
// Forward numbers equal sngnn2d::Engine's on the same model (same kernels, same order).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sngnn2d/graph.hpp"
#include "sngnn2d/model.hpp"
#include "sngnn2d/training/backward.hpp"

namespace sngnn2d::training {

/// One model tensor in the flat parameter vector.
struct TensorSlot {
  std::string name;                 ///< model tensor name, e.g. "gnn.3.coeff"
  std::vector<std::uint32_t> dims;  ///< shape, as in the model file
  std::size_t offset = 0;           ///< first element in the flat vector
  std::size_t size = 0;             ///< number of elements
  bool is_bias = false;             ///< a bias vector (excluded from weight decay by default)
};

/// Offsets of one R-GCN layer's tensors (elements into the parameter vector or the expanded
/// gradient).
struct RgcnSlots {
  int in = 0;
  int out = 0;
  Activation activation = Activation::Identity;
  std::size_t basis = 0, coeff = 0, self = 0, bias = 0;  ///< in the parameter vector
  std::size_t d_relations = 0, d_self = 0, d_bias = 0;   ///< in the expanded gradient
};

/// Offsets of one transposed convolution's tensors.
struct DeconvSlots {
  int in_channels = 0;
  DeconvSpec spec;
  std::size_t weight = 0, bias = 0;      ///< in the parameter vector
  std::size_t d_weight = 0, d_bias = 0;  ///< in the expanded gradient (packed weight)
};

/// Where everything of a model lives in the flat parameter vector and the expanded gradient.
class ParameterLayout {
 public:
  /// An empty layout (no tensors).
  ParameterLayout() = default;
  /// The layout of `header`'s architecture.
  /// @throws ConfigError when the header is not a usable architecture (as Model::check).
  explicit ParameterLayout(const ModelHeader& header);

  /// Every tensor, in Model::expectedTensors() order.
  const std::vector<TensorSlot>& tensors() const { return tensors_; }
  /// The slot of the tensor called `name`. @throws ConfigError when there is none.
  const TensorSlot& tensor(const std::string& name) const;
  /// One entry per R-GCN layer, input layer first.
  const std::vector<RgcnSlots>& rgcn() const { return rgcn_; }
  /// One entry per transposed convolution (none for 1d).
  const std::vector<DeconvSlots>& deconvs() const { return deconvs_; }
  /// R, the relations of every layer: numRelations(schema), 24 (schemas 1, 2) or 30 (paper).
  int numRelations() const { return num_relations_; }
  /// B, the basis matrices of every layer.
  int numBases() const { return num_bases_; }
  /// Length of the flat parameter vector (and of a model-form gradient).
  std::size_t numParameters() const { return num_parameters_; }
  /// Length of an expanded gradient, rounded up to a multiple of 16 elements.
  std::size_t numExpanded() const { return num_expanded_; }
  /// Per parameter: 1 when weight decay applies, 0 for biases when `decay_biases` is false.
  std::vector<std::uint8_t> decayMask(bool decay_biases) const;

 private:
  std::vector<TensorSlot> tensors_;
  std::vector<RgcnSlots> rgcn_;
  std::vector<DeconvSlots> deconvs_;
  int num_relations_ = 0;
  int num_bases_ = 0;
  std::size_t num_parameters_ = 0;
  std::size_t num_expanded_ = 0;
};

/// A training example: a graph from the model's GraphBuilder and its target.
struct Sample {
  const Graph* graph = nullptr;
  /// 2d: the target map, outputSize()^2 (= kMapCells) acceptability values in the engine's cell
  /// order (row-major). Unused for 1d.
  const float* target_map = nullptr;
  /// 1d: the target acceptability at the room node. Unused for 2d.
  float target_score = 0.0f;
};

template <typename T>
class Network;

/// Saved activations and scratch of one forward/backward pass. Grows to the largest graph seen
/// and is reused; one per thread (a Network is shared read-only).
template <typename T>
class Workspace {
 public:
  /// The last forward()'s 2d output: outputSize()^2 x Cout (Cout = 1), row-major map.
  ConstMatrixMap<T> map() const {
    return ConstMatrixMap<T>(images_.empty() ? nullptr : images_.back().data(), map_pixels_,
                             map_channels_);
  }
  /// The last forward()'s 1d output (the room node's value).
  T score() const { return score_; }
  /// The last forward()'s output of R-GCN layer l (num_nodes x widths[l + 1]).
  /// @throws std::out_of_range for a layer the last forward() did not have.
  ConstMatrixMap<T> layerOutput(std::size_t l) const {
    return ConstMatrixMap<T>(acts_.at(l).data(), num_nodes_, widths_.at(l + 1));
  }

 private:
  friend class Network<T>;
  int num_nodes_ = 0;
  std::vector<int> widths_;
  Buffer<T> features_;             // converted input features (T = double only)
  std::vector<Buffer<T>> acts_;    // per R-GCN layer output
  std::vector<Buffer<T>> images_;  // per deconvolution output
  Buffer<T> grad_a_, grad_b_;      // node gradients (ping-pong)
  Buffer<T> image_grad_a_, image_grad_b_;
  DeconvScratch<T> deconv_;
  RgcnScratch<T> rgcn_;
  Eigen::Index map_pixels_ = 0, map_channels_ = 0;
  T score_ = 0;
  T d_score_ = 0;
};

/// The trainable network. Parameters in model-file form (see the top of this file) plus the
/// composed weights the kernels use, kept in sync by refresh().
/// forward(), loss(), lossAndGradient() are const and thread-safe (each thread its Workspace).
template <typename T>
class Network {
 public:
  /// Copies (and converts to T) the tensors of `model`.
  /// @throws ConfigError when the model does not check() (architecture, tensor shapes).
  explicit Network(const Model& model);

  /// The model with the current parameters (as float), ready for saveModel() and Engine. The
  /// header is the one given to the constructor or set with setHeader().
  Model toModel() const;
  /// The model header (architecture and descriptive fields).
  const ModelHeader& header() const { return header_; }
  /// Replaces the header's descriptive fields (name, version, trained, seed, metadata).
  /// @throws ConfigError when the architecture fields differ from the current header's.
  void setHeader(const ModelHeader& header);
  /// Where each tensor sits in parameters() and in an expanded gradient.
  const ParameterLayout& layout() const { return layout_; }
  /// Length of parameters() (40761 for the default 2D architecture).
  std::size_t numParameters() const { return params_.size(); }

  /// The flat parameter vector (layout()).
  const std::vector<T>& parameters() const { return params_; }
  /// Mutable access. Call refresh() after changing values, before the next forward(); never
  /// while another thread runs forward() or lossAndGradient().
  std::vector<T>& parameters() { return params_; }
  /// Recomposes the kernels' weights (W_r, the lattice stack, packed deconvolutions).
  void refresh();

  /// Which lattice computation the R-GCN layers use (default Im2col, as the engine).
  void setLatticePath(LatticePath path) { path_ = path; }
  /// The current lattice computation.
  LatticePath latticePath() const { return path_; }

  /// Forward pass, activations saved in `ws`; read the output with ws.map() / ws.score().
  /// @throws ConfigError when the graph does not fit the model (grid size, node features).
  void forward(const Graph& g, Workspace<T>& ws) const;
  /// forward() and the sample's loss. @throws ConfigError as forward() or for a missing target.
  T loss(const Sample& sample, Workspace<T>& ws) const;
  /// forward(), loss and backward: ACCUMULATES the sample's expanded gradient (layout()
  /// .numExpanded() values) into `expanded`. Returns the loss. @throws as loss().
  T lossAndGradient(const Sample& sample, Workspace<T>& ws, T* expanded) const;
  /// Writes the model-form gradient (numParameters() values) of an expanded gradient.
  void projectGradient(const T* expanded, T* grad) const;
  /// Throws ConfigError (message prefixed with `where`) unless `sample.graph` fits this model:
  /// present, grid_n equal to the model's (0 for 1d), the model's graph schema, features of
  /// num_nodes x num_features, a valid room node. (A 2d sample's target_map is checked by loss()
  /// and lossAndGradient().)
  void checkSample(const Sample& sample, const char* where) const;

  /// The composed weights of R-GCN layer l (for tests and tools). @throws std::out_of_range.
  const RgcnWeights<T>& rgcnWeights(std::size_t l) const { return rgcn_.at(l); }
  /// The packed weights of deconvolution d (for tests and tools). @throws std::out_of_range.
  const DeconvWeights<T>& deconvWeights(std::size_t d) const { return deconv_.at(d); }

 private:
  void backward(const Graph& g, Workspace<T>& ws, T* expanded) const;

  ModelHeader header_;
  ParameterLayout layout_;
  std::vector<T> params_;
  std::vector<RgcnWeights<T>> rgcn_;
  std::vector<DeconvWeights<T>> deconv_;
  LatticePath path_ = LatticePath::Im2col;
  int max_width_ = 0;
  std::size_t max_image_values_ = 0;  // largest deconvolution output (values)
};

extern template class Network<float>;
extern template class Network<double>;

}  // namespace sngnn2d::training
