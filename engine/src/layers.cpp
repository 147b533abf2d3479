#include "sngnn2d/layers.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <string>

#include "sngnn2d/errors.hpp"
#include "sngnn2d/gemm.hpp"

namespace sngnn2d {

RgcnLayer RgcnLayer::fromModel(const Model& model, int index, Activation activation) {
  const std::string p = "gnn." + std::to_string(index) + ".";
  const Tensor& basis = model.tensor(p + "basis");
  const Tensor& coeff = model.tensor(p + "coeff");
  const Tensor& self = model.tensor(p + "self");
  const Tensor& bias = model.tensor(p + "bias");
  RgcnLayer layer;
  const int nb = static_cast<int>(basis.dims[0]);
  layer.in = static_cast<int>(basis.dims[1]);
  layer.out = static_cast<int>(basis.dims[2]);
  const int nr = static_cast<int>(coeff.dims[0]);
  const std::size_t mat = static_cast<std::size_t>(layer.in) * layer.out;
  layer.relation_weights.assign(nr, RowMatrixXf::Zero(layer.in, layer.out));
  for (int r = 0; r < nr; ++r) {
    for (int b = 0; b < nb; ++b) {
      layer.relation_weights[r] += coeff.data[static_cast<std::size_t>(r) * nb + b] *
                                   ConstRowMap(basis.data.data() + b * mat, layer.in, layer.out);
    }
  }
  layer.self = ConstRowMap(self.data.data(), layer.in, layer.out);
  layer.bias = Eigen::Map<const Eigen::RowVectorXf>(bias.data.data(), layer.out);
  layer.activation = activation;
  layer.finalize();
  return layer;
}

void RgcnLayer::finalize() {
  if (static_cast<int>(relation_weights.size()) != kNumRelations) {
    grid_stack.resize(0, 0);
    winograd.clear();
    return;
  }
  grid_stack.resize(9 * in, out);
  for (int b = 0; b < 9; ++b) {
    grid_stack.middleRows(b * in, in) = relation_weights[static_cast<int>(kLattice[b].relation)];
  }
  grid_stack.topRows(in) += self;
  // The kernel tap g[u][v] (u, v in 0..2) is the matrix of the neighbour at (u - 1, v - 1); the
  // transform U = G g G^T with G = [1 0 0; 1/2 1/2 1/2; 1/2 -1/2 1/2; 0 0 1], in double.
  const double G[4][3] = {{1, 0, 0}, {0.5, 0.5, 0.5}, {0.5, -0.5, 0.5}, {0, 0, 1}};
  const float* tap[3][3] = {};
  for (int b = 0; b < 9; ++b) {
    tap[kLattice[b].di + 1][kLattice[b].dj + 1] =
        grid_stack.data() + static_cast<std::size_t>(b) * in * out;
  }
  const std::size_t mat = static_cast<std::size_t>(in) * out;
  winograd.assign(16 * mat, 0.0f);
  for (int x = 0; x < 4; ++x) {
    for (int y = 0; y < 4; ++y) {
      float* u = winograd.data() + static_cast<std::size_t>(x * 4 + y) * mat;
      for (std::size_t q = 0; q < mat; ++q) {
        double sum = 0.0;
        for (int a = 0; a < 3; ++a) {
          for (int c = 0; c < 3; ++c) sum += G[x][a] * G[y][c] * tap[a][c][q];
        }
        u[q] = static_cast<float>(sum);
      }
    }
  }
}

DeconvLayer DeconvLayer::fromModel(const Model& model, int index) {
  const std::string p = "deconv." + std::to_string(index) + ".";
  const Tensor& w = model.tensor(p + "weight");
  const Tensor& b = model.tensor(p + "bias");
  const DeconvSpec& spec = model.header.deconvs.at(index);
  DeconvLayer layer;
  layer.in_channels = static_cast<int>(w.dims[0]);
  layer.out_channels = static_cast<int>(w.dims[1]);
  layer.kernel = spec.kernel;
  layer.stride = spec.stride;
  layer.padding = spec.padding;
  layer.activation = spec.activation;
  const int k = layer.kernel, co_n = layer.out_channels;
  layer.weight.resize(layer.in_channels, k * k * co_n);
  for (int ci = 0; ci < layer.in_channels; ++ci)
    for (int co = 0; co < co_n; ++co)
      for (int ky = 0; ky < k; ++ky)
        for (int kx = 0; kx < k; ++kx)
          layer.weight(ci, (ky * k + kx) * co_n + co) =
              w.data[((static_cast<std::size_t>(ci) * co_n + co) * k + ky) * k + kx];
  layer.bias = Eigen::Map<const Eigen::RowVectorXf>(b.data.data(), co_n);
  return layer;
}

namespace {

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define SNGNN2D_HAVE_AVX2_EXP 1
// exp(x) for 8 floats (Cephes' polynomial, as Eigen's pexp): range reduction by ln 2, a degree-5
// polynomial, then the exponent bits. Relative error about 2e-7 over [-87, 88].
__attribute__((target("avx2,fma"))) inline __m256 exp256(__m256 x) {
  x = _mm256_min_ps(_mm256_max_ps(x, _mm256_set1_ps(-87.3f)), _mm256_set1_ps(88.3f));
  const __m256 fx = _mm256_floor_ps(
      _mm256_fmadd_ps(x, _mm256_set1_ps(1.44269504088896341f), _mm256_set1_ps(0.5f)));
  x = _mm256_fnmadd_ps(fx, _mm256_set1_ps(0.693359375f), x);
  x = _mm256_fnmadd_ps(fx, _mm256_set1_ps(-2.12194440e-4f), x);
  __m256 y = _mm256_set1_ps(1.9875691500e-4f);
  y = _mm256_fmadd_ps(y, x, _mm256_set1_ps(1.3981999507e-3f));
  y = _mm256_fmadd_ps(y, x, _mm256_set1_ps(8.3334519073e-3f));
  y = _mm256_fmadd_ps(y, x, _mm256_set1_ps(4.1665795894e-2f));
  y = _mm256_fmadd_ps(y, x, _mm256_set1_ps(1.6666665459e-1f));
  y = _mm256_fmadd_ps(y, x, _mm256_set1_ps(5.0000001201e-1f));
  y = _mm256_fmadd_ps(y, _mm256_mul_ps(x, x), _mm256_add_ps(x, _mm256_set1_ps(1.0f)));
  const __m256i e =
      _mm256_slli_epi32(_mm256_add_epi32(_mm256_cvtps_epi32(fx), _mm256_set1_epi32(127)), 23);
  return _mm256_mul_ps(y, _mm256_castsi256_ps(e));
}

__attribute__((target("avx2,fma"))) void eluAvx2(float* d, std::size_t n) {
  const __m256 zero = _mm256_setzero_ps(), one = _mm256_set1_ps(1.0f);
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 x = _mm256_loadu_ps(d + i);
    const __m256 neg = _mm256_sub_ps(exp256(_mm256_min_ps(x, zero)), one);
    _mm256_storeu_ps(d + i, _mm256_add_ps(_mm256_max_ps(x, zero), neg));
  }
  for (; i < n; ++i) d[i] = d[i] > 0.0f ? d[i] : std::expm1(d[i]);
}

__attribute__((target("avx2,fma"))) void sigmoidAvx2(float* d, std::size_t n) {
  const __m256 one = _mm256_set1_ps(1.0f);
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 x = _mm256_loadu_ps(d + i);
    const __m256 e = exp256(_mm256_sub_ps(_mm256_setzero_ps(), x));
    _mm256_storeu_ps(d + i, _mm256_div_ps(one, _mm256_add_ps(one, e)));
  }
  for (; i < n; ++i) d[i] = 1.0f / (1.0f + std::exp(-d[i]));
}
#endif

bool useAvx2() {
  return activeGemmKernel() == GemmKernel::Avx2Fma;
}

}  // namespace

void applyActivation(Activation activation, float* data, std::size_t n) {
#ifdef SNGNN2D_HAVE_AVX2_EXP
  if (activation == Activation::Elu && useAvx2()) return eluAvx2(data, n);
  if (activation == Activation::Sigmoid && useAvx2()) return sigmoidAvx2(data, n);
#endif
  Eigen::Map<Eigen::ArrayXf> a(data, static_cast<Eigen::Index>(n));
  switch (activation) {
    case Activation::Identity:
      return;
    case Activation::Elu: {
      // Eigen does not vectorise exp() inside select(); evaluate exp(min(x, 0)) into a small
      // buffer first (vectorised), then blend. Chunked so nothing is allocated.
      constexpr Eigen::Index kChunk = 256;
      alignas(32) float buf[kChunk];
      for (Eigen::Index first = 0; first < a.size(); first += kChunk) {
        const Eigen::Index len = std::min(kChunk, a.size() - first);
        auto x = a.segment(first, len);
        Eigen::Map<Eigen::ArrayXf> e(buf, len);
        e = x.min(0.0f).exp() - 1.0f;
        x = x.max(0.0f) + e;  // x > 0: x + 0; x <= 0: 0 + (exp(x) - 1)
      }
      return;
    }
    case Activation::LeakyRelu:
      a = a.max(0.0f) + 0.01f * a.min(0.0f);
      return;
    case Activation::Relu:
      a = a.max(0.0f);
      return;
    case Activation::Sigmoid: {
      constexpr Eigen::Index kChunk = 256;
      alignas(32) float buf[kChunk];
      for (Eigen::Index first = 0; first < a.size(); first += kChunk) {
        const Eigen::Index len = std::min(kChunk, a.size() - first);
        auto x = a.segment(first, len);
        Eigen::Map<Eigen::ArrayXf> e(buf, len);
        e = (-x).exp();
        x = 1.0f / (1.0f + e);
      }
      return;
    }
    case Activation::Tanh:
      a = a.tanh();
      return;
  }
}

namespace {

// im2col of the grid lattice: row (i, j) of `cols` holds the node's own features and its 8
// neighbours' (zero outside), in kLattice order. W > 0: the width `in` known at compile time.
template <int W>
void im2colLattice(const float* h, int n, int in, float* cols) {
  const std::size_t width = W > 0 ? static_cast<std::size_t>(W) : static_cast<std::size_t>(in);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      float* row = cols + static_cast<std::size_t>(i * n + j) * 9 * width;
      for (int b = 0; b < 9; ++b) {
        const int si = i + kLattice[b].di, sj = j + kLattice[b].dj;
        float* dst = row + b * width;
        if (si < 0 || si >= n || sj < 0 || sj >= n) {
          std::memset(dst, 0, width * sizeof(float));
        } else {
          std::memcpy(dst, h + static_cast<std::size_t>(si * n + sj) * width,
                      width * sizeof(float));
        }
      }
    }
  }
}

#ifdef SNGNN2D_HAVE_AVX2_EXP
// The input transform V = B^T d B of one tile, 8 channels at a time; returns the channels done.
__attribute__((target("avx2,fma"))) int winogradInputAvx2(const float* const (&d)[4][4],
                                                          float* const (&dst)[16], int in) {
  int ch = 0;
  for (; ch + 8 <= in; ch += 8) {
    __m256 w[4][4];
    for (int c = 0; c < 4; ++c) {
      const __m256 d0 = _mm256_loadu_ps(d[0][c] + ch), d1 = _mm256_loadu_ps(d[1][c] + ch);
      const __m256 d2 = _mm256_loadu_ps(d[2][c] + ch), d3 = _mm256_loadu_ps(d[3][c] + ch);
      w[0][c] = _mm256_sub_ps(d0, d2);
      w[1][c] = _mm256_add_ps(d1, d2);
      w[2][c] = _mm256_sub_ps(d2, d1);
      w[3][c] = _mm256_sub_ps(d1, d3);
    }
    for (int x = 0; x < 4; ++x) {
      _mm256_storeu_ps(dst[x * 4 + 0] + ch, _mm256_sub_ps(w[x][0], w[x][2]));
      _mm256_storeu_ps(dst[x * 4 + 1] + ch, _mm256_add_ps(w[x][1], w[x][2]));
      _mm256_storeu_ps(dst[x * 4 + 2] + ch, _mm256_sub_ps(w[x][2], w[x][1]));
      _mm256_storeu_ps(dst[x * 4 + 3] + ch, _mm256_sub_ps(w[x][1], w[x][3]));
    }
  }
  return ch;
}

// The output transform Y = A^T M A of one tile, 8 channels at a time; returns the channels done.
__attribute__((target("avx2,fma"))) int winogradOutputAvx2(const float* const (&src)[16],
                                                           float* y00, float* y01, float* y10,
                                                           float* y11, int outw) {
  int co = 0;
  for (; co + 8 <= outw; co += 8) {
    __m256 s0[4], s1[4];
    for (int y = 0; y < 4; ++y) {
      const __m256 m0 = _mm256_loadu_ps(src[y] + co), m1 = _mm256_loadu_ps(src[4 + y] + co);
      const __m256 m2 = _mm256_loadu_ps(src[8 + y] + co), m3 = _mm256_loadu_ps(src[12 + y] + co);
      s0[y] = _mm256_add_ps(_mm256_add_ps(m0, m1), m2);
      s1[y] = _mm256_sub_ps(_mm256_sub_ps(m1, m2), m3);
    }
    _mm256_storeu_ps(y00 + co, _mm256_add_ps(_mm256_add_ps(s0[0], s0[1]), s0[2]));
    _mm256_storeu_ps(y01 + co, _mm256_sub_ps(_mm256_sub_ps(s0[1], s0[2]), s0[3]));
    _mm256_storeu_ps(y10 + co, _mm256_add_ps(_mm256_add_ps(s1[0], s1[1]), s1[2]));
    _mm256_storeu_ps(y11 + co, _mm256_sub_ps(_mm256_sub_ps(s1[1], s1[2]), s1[3]));
  }
  return co;
}
#endif

// The grid lattice by Winograd F(2x2, 3x3) (Lavin and Gray 2016): the n x n grid (n even) in
// 2 x 2 output tiles, each from a 4 x 4 input patch (zero outside the grid); per tile and channel
// V = B^T d B, then 16 products M_e = V_e U_e (tiles x in times in x out), then Y = A^T M A.
// `count` grids at once (a batch of scenes, Engine::inferBatch): grid g is read from hs[g] and its
// rows (n * n x outw) are written to outs[g]; their tiles are stacked, so the 16 products are of
// (count * tiles) x in x out. Each product row depends on its own tile only (gemm.hpp's kernels
// compute every row of C alike), so a grid's result does not depend on `count`. `work` is scratch.
void latticeWinograd(const float* const* hs, float* const* outs, int count, int n, int in, int outw,
                     const std::vector<float>& u, std::vector<float>& work) {
  const int t = n / 2;  // tiles per side
  const std::size_t grid_tiles = static_cast<std::size_t>(t) * t;
  const std::size_t tiles = grid_tiles * count;
  const std::size_t vsize = 16 * tiles * in, msize = 16 * tiles * outw;
  if (work.size() < vsize + msize + in) work.resize(vsize + msize + in);
  float* v = work.data();
  float* m = v + vsize;
  float* zero = m + msize;
  std::fill(zero, zero + in, 0.0f);
  for (int gi = 0; gi < count; ++gi) {
    const float* h = hs[gi];
    const auto pixel = [&](int r, int c) -> const float* {
      return r < 0 || r >= n || c < 0 || c >= n ? zero
                                                : h + (static_cast<std::size_t>(r) * n + c) * in;
    };
    for (int ti = 0; ti < t; ++ti) {
      for (int tj = 0; tj < t; ++tj) {
        const std::size_t tile =
            static_cast<std::size_t>(gi) * grid_tiles + static_cast<std::size_t>(ti) * t + tj;
        const float* d[4][4];
        for (int r = 0; r < 4; ++r) {
          for (int c = 0; c < 4; ++c) d[r][c] = pixel(2 * ti - 1 + r, 2 * tj - 1 + c);
        }
        float* dst[16];
        for (int e = 0; e < 16; ++e) dst[e] = v + (e * tiles + tile) * in;
        int ch = 0;
#ifdef SNGNN2D_HAVE_AVX2_EXP
        if (useAvx2()) ch = winogradInputAvx2(d, dst, in);
#endif
        for (; ch < in; ++ch) {
          float w[4][4];  // B^T d: rows combined
          for (int c = 0; c < 4; ++c) {
            const float d0 = d[0][c][ch], d1 = d[1][c][ch], d2 = d[2][c][ch], d3 = d[3][c][ch];
            w[0][c] = d0 - d2;
            w[1][c] = d1 + d2;
            w[2][c] = d2 - d1;
            w[3][c] = d1 - d3;
          }
          for (int x = 0; x < 4; ++x) {  // (B^T d) B: columns combined
            dst[x * 4 + 0][ch] = w[x][0] - w[x][2];
            dst[x * 4 + 1][ch] = w[x][1] + w[x][2];
            dst[x * 4 + 2][ch] = w[x][2] - w[x][1];
            dst[x * 4 + 3][ch] = w[x][1] - w[x][3];
          }
        }
      }
    }
  }
  const std::size_t mat = static_cast<std::size_t>(in) * outw;
  for (int e = 0; e < 16; ++e) {
    gemm(static_cast<int>(tiles), outw, in, v + e * tiles * in, in, u.data() + e * mat, outw,
         m + e * tiles * outw, outw);
  }
  for (int gi = 0; gi < count; ++gi) {
    float* const out = outs[gi];
    for (int ti = 0; ti < t; ++ti) {
      for (int tj = 0; tj < t; ++tj) {
        const std::size_t tile =
            static_cast<std::size_t>(gi) * grid_tiles + static_cast<std::size_t>(ti) * t + tj;
        const float* src[16];
        for (int e = 0; e < 16; ++e) src[e] = m + (e * tiles + tile) * outw;
        float* y00 = out + (static_cast<std::size_t>(2 * ti) * n + 2 * tj) * outw;
        float* y01 = y00 + outw;
        float* y10 = y00 + static_cast<std::size_t>(n) * outw;
        float* y11 = y10 + outw;
        int co = 0;
#ifdef SNGNN2D_HAVE_AVX2_EXP
        if (useAvx2()) co = winogradOutputAvx2(src, y00, y01, y10, y11, outw);
#endif
        for (; co < outw; ++co) {
          float s[2][4];  // A^T M: rows combined
          for (int y = 0; y < 4; ++y) {
            const float m0 = src[y][co], m1 = src[4 + y][co], m2 = src[8 + y][co],
                        m3 = src[12 + y][co];
            s[0][y] = m0 + m1 + m2;
            s[1][y] = m1 - m2 - m3;
          }
          y00[co] = s[0][0] + s[0][1] + s[0][2];
          y01[co] = s[0][1] - s[0][2] - s[0][3];
          y10[co] = s[1][0] + s[1][1] + s[1][2];
          y11[co] = s[1][1] - s[1][2] - s[1][3];
        }
      }
    }
  }
}

// SNGNN2D_LATTICE=im2col keeps the product of im2col and grid_stack (the reference form).
bool useWinograd() {
  static const bool yes = [] {
    const char* v = std::getenv("SNGNN2D_LATTICE");
    return v == nullptr || std::string(v) != "im2col";
  }();
  return yes;
}

}  // namespace

namespace {

// Whether the layer computes g's grid lattice as a convolution, and whether by Winograd.
bool hasLattice(const Graph& g, const RgcnLayer& layer) {
  return g.grid_n > 0 && layer.grid_stack.rows() == 9 * layer.in;
}
bool winogradLattice(const Graph& g, const RgcnLayer& layer) {
  return hasLattice(g, layer) && g.grid_n % 2 == 0 && !layer.winograd.empty() && useWinograd();
}

// Everything of an R-GCN layer but the lattice (already in out's first grid_nodes rows): the
// self-connection of the other nodes, the bias, the per-relation messages, the activation.
void rgcnRest(const Graph& g, const RgcnLayer& layer, const float* hd, float* od, bool lattice,
              std::vector<float>& scratch) {
  const int in = layer.in, outw = layer.out;
  const int grid_nodes = lattice ? g.grid_n * g.grid_n : 0;
  ConstRowMap h(hd, g.num_nodes, in);
  RowMap out(od, g.num_nodes, outw);
  const int rest = g.num_nodes - grid_nodes;
  if (rest > 0) {
    gemm(rest, outw, in, h.data() + static_cast<std::size_t>(grid_nodes) * in, in,
         layer.self.data(), outw, out.data() + static_cast<std::size_t>(grid_nodes) * outw, outw);
  }
  out.rowwise() += layer.bias;
  for (int r = 0; r < static_cast<int>(layer.relation_weights.size()); ++r) {
    if (lattice && r >= kFirstLatticeRelation) break;  // done by the caller
    const RelationEdges& rel = g.relations[r];
    const int d = static_cast<int>(rel.dst.size());
    if (d == 0) continue;
    const std::size_t need = static_cast<std::size_t>(d) * (in + outw);
    if (scratch.size() < need) scratch.resize(need);
    RowMap agg(scratch.data(), d, in);
    RowMap msg(scratch.data() + static_cast<std::size_t>(d) * in, d, outw);
    // Aggregate first (per-destination weighted sum of source rows), then one product per
    // relation: d x in x out multiply-adds instead of edges x in x out.
    for (int k = 0; k < d; ++k) {
      const int e0 = rel.offsets[k], e1 = rel.offsets[k + 1];
      float* dst = agg.data() + static_cast<std::size_t>(k) * in;
      const float* src = h.data() + static_cast<std::size_t>(rel.src[e0]) * in;
      const float w0 = rel.norm[e0];
      for (int c = 0; c < in; ++c) dst[c] = w0 * src[c];
      for (int e = e0 + 1; e < e1; ++e) {
        const float* se = h.data() + static_cast<std::size_t>(rel.src[e]) * in;
        const float w = rel.norm[e];
        for (int c = 0; c < in; ++c) dst[c] += w * se[c];
      }
    }
    gemm(d, outw, in, agg.data(), in, layer.relation_weights[r].data(), outw, msg.data(), outw);
    for (int k = 0; k < d; ++k) {
      float* o = out.data() + static_cast<std::size_t>(rel.dst[k]) * outw;
      const float* m = msg.data() + static_cast<std::size_t>(k) * outw;
      for (int c = 0; c < outw; ++c) o[c] += m[c];
    }
  }
  applyActivation(layer.activation, out.data(), static_cast<std::size_t>(out.size()));
}

}  // namespace

bool rgcnLattice(const Graph& g, const RgcnLayer& layer, const ConstRowMap& h, RowMap out,
                 std::vector<float>& scratch) {
  const int in = layer.in, outw = layer.out;
  const int n = g.grid_n;
  const bool lattice = hasLattice(g, layer);
  const int grid_nodes = lattice ? n * n : 0;
  if (winogradLattice(g, layer)) {
    const float* hs[1] = {h.data()};
    float* outs[1] = {out.data()};
    latticeWinograd(hs, outs, 1, n, in, outw, layer.winograd, scratch);
  } else if (lattice) {
    // im2col: row (i, j) holds the node's own features and its 8 neighbours' (zero outside).
    const std::size_t need = static_cast<std::size_t>(grid_nodes) * 9 * in;
    if (scratch.size() < need) scratch.resize(need);
    RowMap cols(scratch.data(), grid_nodes, 9 * in);
    // The widths models use get a copy of known size, which the compiler inlines as a few
    // vector moves: a library call per 24-float block was 17 % of a forward pass (issue 16).
    switch (in) {
      case 8:
        im2colLattice<8>(h.data(), n, in, scratch.data());
        break;
      case 16:
        im2colLattice<16>(h.data(), n, in, scratch.data());
        break;
      case 21:
        im2colLattice<21>(h.data(), n, in, scratch.data());
        break;
      case 23:
        im2colLattice<23>(h.data(), n, in, scratch.data());
        break;
      case 24:
        im2colLattice<24>(h.data(), n, in, scratch.data());
        break;
      case 32:
        im2colLattice<32>(h.data(), n, in, scratch.data());
        break;
      default:
        im2colLattice<0>(h.data(), n, in, scratch.data());
        break;
    }
    gemm(grid_nodes, outw, 9 * in, cols.data(), 9 * in, layer.grid_stack.data(), outw, out.data(),
         outw);
  }
  return lattice;
}

void rgcnForward(const Graph& g, const RgcnLayer& layer, const ConstRowMap& h, RowMap out,
                 std::vector<float>& scratch) {
  const bool lattice = rgcnLattice(g, layer, h, out, scratch);
  rgcnRest(g, layer, h.data(), out.data(), lattice, scratch);
}

void rgcnForwardBatch(std::span<const Graph* const> graphs, const RgcnLayer& layer,
                      std::span<const float* const> h, std::span<float* const> out,
                      std::vector<float>& scratch, const float* shared_lattice) {
  if (h.size() != graphs.size() || out.size() != graphs.size()) {
    throw std::invalid_argument("rgcnForwardBatch: " + std::to_string(graphs.size()) + " graphs, " +
                                std::to_string(h.size()) + " inputs, " +
                                std::to_string(out.size()) + " outputs");
  }
  // The graphs whose lattice goes through Winograd with the first one's grid: one stacked pass.
  // Any other graph (another grid, odd side, no lattice) takes the single-graph path.
  std::size_t stacked = 0;
  const int n = graphs.empty() ? 0 : graphs[0]->grid_n;
  for (const Graph* g : graphs) {
    if (g->grid_n == n && winogradLattice(*g, layer)) ++stacked;
  }
  if (shared_lattice != nullptr && !graphs.empty()) {
    bool all = true;
    for (const Graph* g : graphs) all = all && g->grid_n == n && hasLattice(*g, layer);
    if (all) {
      const std::size_t floats = static_cast<std::size_t>(n) * n * layer.out;
      for (std::size_t s = 0; s < graphs.size(); ++s) {
        std::copy(shared_lattice, shared_lattice + floats, out[s]);
        rgcnRest(*graphs[s], layer, h[s], out[s], true, scratch);
      }
      return;
    }
  }
  if (stacked == graphs.size() && stacked > 0) {
    latticeWinograd(h.data(), out.data(), static_cast<int>(stacked), n, layer.in, layer.out,
                    layer.winograd, scratch);
    for (std::size_t s = 0; s < graphs.size(); ++s) {
      rgcnRest(*graphs[s], layer, h[s], out[s], true, scratch);
    }
    return;
  }
  for (std::size_t s = 0; s < graphs.size(); ++s) {
    const Graph& g = *graphs[s];
    rgcnForward(g, layer, ConstRowMap(h[s], g.num_nodes, layer.in),
                RowMap(out[s], g.num_nodes, layer.out), scratch);
  }
}

namespace {

// Bias, col2im and activation of one transposed convolution's image from its product `cols`.
void deconvFinish(const DeconvLayer& layer, int size, const float* cols, RowMap out) {
  const int k = layer.kernel, co_n = layer.out_channels;
  out.rowwise() = layer.bias;
  // The channel counts models use get a loop of known length (vectorised, no loop overhead per
  // tap): the generic one was 17 % of a forward pass (issue 16). Same sums in the same order.
  switch (co_n) {
    case 1:
      col2imAdd<float, 1>(cols, size, k, layer.stride, layer.padding, 1, out.data());
      break;
    case 8:
      col2imAdd<float, 8>(cols, size, k, layer.stride, layer.padding, 8, out.data());
      break;
    case 16:
      col2imAdd<float, 16>(cols, size, k, layer.stride, layer.padding, 16, out.data());
      break;
    default:
      col2imAdd(cols, size, k, layer.stride, layer.padding, co_n, out.data());
      break;
  }
  applyActivation(layer.activation, out.data(), static_cast<std::size_t>(out.size()));
}

}  // namespace

void deconvForward(const DeconvLayer& layer, int size, const ConstRowMap& in, RowMap out,
                   std::vector<float>& cols) {
  const int k = layer.kernel, co_n = layer.out_channels;
  const int pixels = size * size;
  const std::size_t need = static_cast<std::size_t>(pixels) * k * k * co_n;
  if (cols.size() < need) cols.resize(need);
  RowMap c(cols.data(), pixels, k * k * co_n);
  // Every input pixel's contribution to its k x k window.
  gemm(pixels, k * k * co_n, layer.in_channels, in.data(), layer.in_channels, layer.weight.data(),
       k * k * co_n, c.data(), k * k * co_n);
  deconvFinish(layer, size, cols.data(), out);
}

void deconvForwardBatch(const DeconvLayer& layer, int size, int count, const float* in,
                        std::span<float* const> out, std::vector<float>& cols) {
  if (count < 0 || out.size() != static_cast<std::size_t>(count)) {
    throw std::invalid_argument("deconvForwardBatch: " + std::to_string(count) + " images, " +
                                std::to_string(out.size()) + " outputs");
  }
  const int k = layer.kernel, co_n = layer.out_channels;
  const int pixels = size * size;
  const std::size_t window = static_cast<std::size_t>(k) * k * co_n;
  const std::size_t need = static_cast<std::size_t>(pixels) * count * window;
  if (cols.size() < need) cols.resize(need);
  // All images' pixels in one product (each row of C is computed alike whatever m is).
  gemm(pixels * count, static_cast<int>(window), layer.in_channels, in, layer.in_channels,
       layer.weight.data(), static_cast<int>(window), cols.data(), static_cast<int>(window));
  const int osize = layer.outputSize(size);
  for (int s = 0; s < count; ++s) {
    deconvFinish(
        layer, size, cols.data() + static_cast<std::size_t>(s) * pixels * window,
        RowMap(out[static_cast<std::size_t>(s)], static_cast<Eigen::Index>(osize) * osize, co_n));
  }
}

}  // namespace sngnn2d
