// Training kernels: the forward passes of engine/src/layers.cpp, re-implemented on a scalar type
// T with what the backward passes need, and their backward passes.
//
// T = float is what the trainers run; T = double is for gradient checks against central finite
// differences. Both are explicitly instantiated in backward.cpp (no other T links).
//
// Layout, as in the engine: activations are one node (or one pixel) per row, row-major; an
// N x N image with C channels is an (N * N) x C matrix in row-major pixel order ("HWC").
//
// Every backward function takes the gradient of a scalar loss L w.r.t. the layer's output
// (`d_out`, the same shape as the output), ACCUMULATES (+=) the gradients of the layer's weights
// into the buffers it is given, and WRITES (=) the gradient w.r.t. the layer's input when asked
// for it (a null pointer skips that work, e.g. for the first layer, whose input is the data).
// `d_out` is overwritten with the gradient w.r.t. the pre-activation.
//
// R-GCN weights come in two forms:
//   model form   basis V_b [B, in, out], coeff a_rb [R, B], self W_0 [in, out], bias [out]
//   composed     W_r = sum_b a_rb V_b for every relation r (what the forward pass multiplies by)
// The backward pass produces dL/dW_r (composed form); backwardBasis() turns those into dL/dV_b and
// dL/da_rb. A trainer sums the composed-form gradients over a batch first and projects once.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "sngnn2d/graph.hpp"
#include "sngnn2d/model.hpp"

namespace sngnn2d::training {

/// Row-major dynamic matrix of T (one node or pixel per row).
template <typename T>
using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
/// Row vector of T.
template <typename T>
using RowVector = Eigen::Matrix<T, 1, Eigen::Dynamic>;
template <typename T>
using MatrixMap = Eigen::Map<Matrix<T>>;
template <typename T>
using ConstMatrixMap = Eigen::Map<const Matrix<T>>;
/// Growable workspace storage, aligned for Eigen's packets. Views always start at data(), so a
/// computation sees the same alignment whichever workspace it runs in (bitwise repeatability).
template <typename T>
using Buffer = std::vector<T, Eigen::aligned_allocator<T>>;

/// A rows x cols view of `buffer`, which grows (never shrinks) to hold it. Contents unspecified.
template <typename T>
MatrixMap<T> viewOf(Buffer<T>& buffer, Eigen::Index rows, Eigen::Index cols) {
  const auto need = static_cast<std::size_t>(rows * cols);
  if (buffer.size() < need) buffer.resize(need);
  return MatrixMap<T>(buffer.data(), rows, cols);
}

/// C (m x n) = A B, or C += A B when `accumulate`: row-major A (m x k, row stride lda), B (k x n,
/// stride ldb), C (stride ldc); C must not alias A or B. For float this is the engine's
/// sngnn2d::gemm (the run-time dispatched AVX2+FMA kernel the inference uses), for double an
/// Eigen product.
template <typename T>
void matmul(int m, int n, int k, const T* a, int lda, const T* b, int ldb, T* c, int ldc,
            bool accumulate);

// ---- Activations ----------------------------------------------------------------------------

/// y = act(z) in place on n values: the functions of sngnn2d::applyActivation (LeakyReLU slope
/// 0.01, ELU alpha 1), written so that Eigen vectorises them (ELU's exp may then differ from the
/// engine's scalar expf in the last bit).
template <typename T>
void forwardActivation(Activation activation, T* data, std::size_t n);

/// grad *= act'(z) on n values, computed from the activation's output y = act(z): ELU y > 0 ? 1 :
/// y + 1; LeakyReLU y > 0 ? 1 : 0.01; ReLU y > 0 ? 1 : 0; sigmoid y (1 - y); tanh 1 - y^2.
/// (At z = 0 exactly: the right derivative for ELU, the left one for ReLU and LeakyReLU.)
template <typename T>
void backwardActivation(Activation activation, const T* y, T* grad, std::size_t n);

// ---- R-GCN ----------------------------------------------------------------------------------

/// How the grid lattice relations (grid self and the 8 neighbours) are computed when the graph
/// has a grid and the layer all kNumRelations relations. A paper-schema layer (30 relations, its
/// own lattice order and typed self edges) always takes the Edges computation, as the engine.
enum class LatticePath {
  /// As the engine: one (n^2 x 9 in) x (9 in x out) product over an im2col of the lattice, the
  /// self-connection of grid nodes folded into the first block. Assumes the builder's lattice
  /// (the 8-neighbourhood, one edge per destination, norm 1); the lattice CSR edges are ignored.
  Im2col,
  /// Every relation through its CSR edges, one aggregate-then-transform product per relation.
  /// Mathematically identical on builder-made graphs; works on any graph.
  Edges,
};

/// One R-GCN layer's weights in composed form, the T analogue of sngnn2d::RgcnLayer:
///   out_i = act( h_i W_0 + b + sum_r sum_{j in N_r(i)} norm_rij h_j W_r ).
template <typename T>
struct RgcnWeights {
  int in = 0;
  int out = 0;
  int num_relations = 0;
  Activation activation = Activation::Identity;
  Matrix<T> relations;   ///< num_relations x (in * out): row r holds W_r (in x out, row-major)
  Matrix<T> self;        ///< in x out, W_0
  RowVector<T> bias;     ///< out
  Matrix<T> grid_stack;  ///< 9 in x out: [W_0 + W_15; W_16; ...; W_23] (empty unless R = 24)
                         ///< (so empty for the paper schema's R = 30: the Edges computation)
  // Transposes for the backward pass, set by compose().
  Matrix<T> relations_t;   ///< num_relations x (out * in): row r holds W_r^T (out x in)
  Matrix<T> self_t;        ///< out x in
  Matrix<T> grid_stack_t;  ///< out x 9 in

  /// W_r (in x out) as a view into `relations`.
  ConstMatrixMap<T> relation(int r) const {
    return ConstMatrixMap<T>(relations.data() + static_cast<Eigen::Index>(r) * in * out, in, out);
  }
  /// W_r^T (out x in) as a view into `relations_t`.
  ConstMatrixMap<T> relationTransposed(int r) const {
    return ConstMatrixMap<T>(relations_t.data() + static_cast<Eigen::Index>(r) * in * out, out, in);
  }
  /// Sets every field from model-form tensors (row-major, shapes as in model.hpp): basis
  /// [num_bases, in, out], coeff [num_relations, num_bases], self [in, out], bias [out].
  void compose(int in_width, int out_width, int relations_count, int num_bases, const T* basis,
               const T* coeff, const T* self_weight, const T* bias_values, Activation act);
};

/// Where backwardRgcn() accumulates the gradients of the composed weights.
template <typename T>
struct RgcnGradients {
  T* relations = nullptr;  ///< num_relations x in x out (row r = dL/dW_r)
  T* self = nullptr;       ///< in x out
  T* bias = nullptr;       ///< out
};

/// Scratch of the R-GCN kernels; grows to the largest graph seen and is reused.
template <typename T>
struct RgcnScratch {
  Buffer<T> cols, d_cols, stack;  // lattice im2col, its gradient, dL/d grid_stack (transposed)
  Buffer<T> agg, msg, d_agg;      // per-relation aggregates, messages, their gradients
  Buffer<T> transposed;           // a transposed operand of a weight-gradient product
};

/// True when forwardRgcn() uses the im2col lattice for this graph, layer and path choice.
template <typename T>
bool usesLattice(const Graph& g, const RgcnWeights<T>& w, LatticePath path) {
  return path == LatticePath::Im2col && g.grid_n > 0 && w.num_relations == kNumRelations &&
         w.grid_stack.rows() == 9 * w.in;
}

/// R-GCN forward: `out` (g.num_nodes x w.out) = layer(h), h is g.num_nodes x w.in. The same
/// computation, in the same order, as sngnn2d::rgcnForward (with LatticePath::Im2col).
template <typename T>
void forwardRgcn(const Graph& g, const RgcnWeights<T>& w, ConstMatrixMap<T> h, MatrixMap<T> out,
                 RgcnScratch<T>& scratch, LatticePath path = LatticePath::Im2col);

/// R-GCN backward. `h` and `out` are the forward's input and output; `d_out` is dL/d out on
/// entry and dL/d(pre-activation) on return. Accumulates into `grads`; writes dL/dh
/// (g.num_nodes x w.in) to `d_h` unless it is null. `path` must be the forward's.
template <typename T>
void backwardRgcn(const Graph& g, const RgcnWeights<T>& w, ConstMatrixMap<T> h,
                  ConstMatrixMap<T> out, MatrixMap<T> d_out, T* d_h, RgcnGradients<T> grads,
                  RgcnScratch<T>& scratch, LatticePath path = LatticePath::Im2col);

/// The basis decomposition's backward: from dL/dW_r (`d_relations`, num_relations x in x out)
/// accumulates dL/dV_b = sum_r a_rb dL/dW_r into `d_basis` [B, in, out] and dL/da_rb =
/// <dL/dW_r, V_b> (Frobenius) into `d_coeff` [R, B].
template <typename T>
void backwardBasis(int num_relations, int num_bases, int in, int out, const T* basis,
                   const T* coeff, const T* d_relations, T* d_basis, T* d_coeff);

// ---- Transposed convolution -----------------------------------------------------------------

/// One transposed convolution's weights in the engine's packed form (sngnn2d::DeconvLayer).
template <typename T>
struct DeconvWeights {
  int in_channels = 0;
  int out_channels = 0;
  int kernel = 0;
  int stride = 1;
  int padding = 0;
  Activation activation = Activation::Identity;
  /// in_channels x (kernel^2 out_channels), column (ky * kernel + kx) * out_channels + co.
  Matrix<T> weight;
  Matrix<T> weight_t;  ///< the transpose of weight, (kernel^2 out_channels) x in_channels
  RowVector<T> bias;   ///< out_channels

  /// Output side for an input of side `input_size`: (in - 1) stride - 2 padding + kernel.
  int outputSize(int input_size) const { return (input_size - 1) * stride - 2 * padding + kernel; }
  /// Sets every field; `torch_weight` is [Cin, Cout, k, k] (PyTorch ConvTranspose2d layout).
  void pack(int cin, const DeconvSpec& spec, const T* torch_weight, const T* bias_values);
  /// Accumulates a packed-form gradient (in_channels x k^2 out_channels) into a PyTorch-layout
  /// gradient [Cin, Cout, k, k].
  void unpackGradient(const T* d_packed, T* d_torch_weight) const;
};

/// Scratch of the transposed-convolution kernels.
template <typename T>
struct DeconvScratch {
  Buffer<T> cols, transposed;
};

/// Transposed-convolution forward: `in` is (size^2) x Cin, `out` is (outputSize(size)^2) x Cout.
/// The same computation as sngnn2d::deconvForward.
template <typename T>
void forwardDeconv(const DeconvWeights<T>& w, int size, ConstMatrixMap<T> in, MatrixMap<T> out,
                   DeconvScratch<T>& scratch);

/// Transposed-convolution backward. `in`, `out` are the forward's; `d_out` is dL/d out on entry
/// and dL/d(pre-activation) on return. Accumulates the packed weight gradient into `d_weight`
/// (Cin x k^2 Cout) and `d_bias` (Cout); writes dL/d in ((size^2) x Cin) to `d_in` unless null.
template <typename T>
void backwardDeconv(const DeconvWeights<T>& w, int size, ConstMatrixMap<T> in,
                    ConstMatrixMap<T> out, MatrixMap<T> d_out, T* d_in, T* d_weight, T* d_bias,
                    DeconvScratch<T>& scratch);

// ---- Loss -----------------------------------------------------------------------------------

/// Mean squared error (1/n) sum_i (y_i - t_i)^2 over n values. When `grad` is not null it gets
/// dL/dy_i = 2 (y_i - t_i) / n (written, not accumulated).
template <typename T>
T mseLoss(const T* y, const float* target, std::size_t n, T* grad);

}  // namespace sngnn2d::training
