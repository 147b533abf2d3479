#include "sngnn2d/gemm.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cstdlib>
#include <cstring>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define SNGNN2D_HAVE_AVX2_KERNEL 1
#endif

namespace sngnn2d {
namespace {

using RowMat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Stride = Eigen::OuterStride<>;

void gemmGeneric(int m, int n, int k, const float* a, int lda, const float* b, int ldb, float* c,
                 int ldc, bool accumulate) {
  Eigen::Map<const RowMat, 0, Stride> A(a, m, k, Stride(lda));
  Eigen::Map<const RowMat, 0, Stride> B(b, k, n, Stride(ldb));
  Eigen::Map<RowMat, 0, Stride> C(c, m, n, Stride(ldc));
  if (k == 0) {
    if (!accumulate) C.setZero();
    return;
  }
  if (accumulate) {
    C.noalias() += A * B;
  } else {
    C.noalias() = A * B;
  }
}

#ifdef SNGNN2D_HAVE_AVX2_KERNEL
// Register-blocked kernel: 4 rows of C by NV x 8 columns live in registers while k runs; the last
// vector of a column block is masked so any n works (Masked false: n is a multiple of 8 and plain
// loads and stores are used, which are cheaper than masked ones). B's column block (k x 24 floats)
// stays in L1.
template <int NV, bool Masked>
__attribute__((target("avx2,fma"))) void blockAvx2(int m, int k, const float* a, int lda,
                                                   const float* b, int ldb, float* c, int ldc,
                                                   bool accumulate, __m256i last_mask) {
  int i = 0;
  for (; i + 4 <= m; i += 4) {
    __m256 acc[4][NV];
    for (int r = 0; r < 4; ++r) {
      for (int v = 0; v < NV; ++v) {
        const float* cp = c + static_cast<long>(i + r) * ldc + 8 * v;
        acc[r][v] = accumulate ? (Masked && v + 1 == NV ? _mm256_maskload_ps(cp, last_mask)
                                                        : _mm256_loadu_ps(cp))
                               : _mm256_setzero_ps();
      }
    }
    const float* a0 = a + static_cast<long>(i) * lda;
    for (int p = 0; p < k; ++p) {
      __m256 bv[NV];
      const float* bp = b + static_cast<long>(p) * ldb;
      for (int v = 0; v < NV; ++v) {
        bv[v] = Masked && v + 1 == NV ? _mm256_maskload_ps(bp + 8 * v, last_mask)
                                      : _mm256_loadu_ps(bp + 8 * v);
      }
      for (int r = 0; r < 4; ++r) {
        const __m256 av = _mm256_broadcast_ss(a0 + static_cast<long>(r) * lda + p);
        for (int v = 0; v < NV; ++v) acc[r][v] = _mm256_fmadd_ps(av, bv[v], acc[r][v]);
      }
    }
    for (int r = 0; r < 4; ++r) {
      for (int v = 0; v < NV; ++v) {
        float* cp = c + static_cast<long>(i + r) * ldc + 8 * v;
        if (Masked && v + 1 == NV) {
          _mm256_maskstore_ps(cp, last_mask, acc[r][v]);
        } else {
          _mm256_storeu_ps(cp, acc[r][v]);
        }
      }
    }
  }
  for (; i < m; ++i) {
    __m256 acc[NV];
    for (int v = 0; v < NV; ++v) {
      const float* cp = c + static_cast<long>(i) * ldc + 8 * v;
      acc[v] = accumulate ? (Masked && v + 1 == NV ? _mm256_maskload_ps(cp, last_mask)
                                                   : _mm256_loadu_ps(cp))
                          : _mm256_setzero_ps();
    }
    for (int p = 0; p < k; ++p) {
      const __m256 av = _mm256_broadcast_ss(a + static_cast<long>(i) * lda + p);
      const float* bp = b + static_cast<long>(p) * ldb;
      for (int v = 0; v < NV; ++v) {
        const __m256 bv = Masked && v + 1 == NV ? _mm256_maskload_ps(bp + 8 * v, last_mask)
                                                : _mm256_loadu_ps(bp + 8 * v);
        acc[v] = _mm256_fmadd_ps(av, bv, acc[v]);
      }
    }
    for (int v = 0; v < NV; ++v) {
      float* cp = c + static_cast<long>(i) * ldc + 8 * v;
      if (Masked && v + 1 == NV) {
        _mm256_maskstore_ps(cp, last_mask, acc[v]);
      } else {
        _mm256_storeu_ps(cp, acc[v]);
      }
    }
  }
}

__attribute__((target("avx2,fma"))) void gemmAvx2(int m, int n, int k, const float* a, int lda,
                                                  const float* b, int ldb, float* c, int ldc,
                                                  bool accumulate) {
  for (int j0 = 0; j0 < n; j0 += 24) {
    const int nb = std::min(24, n - j0);
    const int nv = (nb + 7) / 8;
    const int lanes = nb - 8 * (nv - 1);  // 1..8 valid lanes in the last vector
    const __m256i mask =
        _mm256_cmpgt_epi32(_mm256_set1_epi32(lanes), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    const bool masked = lanes != 8;
    switch (nv * 2 + (masked ? 1 : 0)) {
      case 2:
        blockAvx2<1, false>(m, k, a, lda, b + j0, ldb, c + j0, ldc, accumulate, mask);
        break;
      case 3:
        blockAvx2<1, true>(m, k, a, lda, b + j0, ldb, c + j0, ldc, accumulate, mask);
        break;
      case 4:
        blockAvx2<2, false>(m, k, a, lda, b + j0, ldb, c + j0, ldc, accumulate, mask);
        break;
      case 5:
        blockAvx2<2, true>(m, k, a, lda, b + j0, ldb, c + j0, ldc, accumulate, mask);
        break;
      case 6:
        blockAvx2<3, false>(m, k, a, lda, b + j0, ldb, c + j0, ldc, accumulate, mask);
        break;
      default:
        blockAvx2<3, true>(m, k, a, lda, b + j0, ldb, c + j0, ldc, accumulate, mask);
        break;
    }
  }
}

bool cpuHasAvx2Fma() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}
#else
bool cpuHasAvx2Fma() {
  return false;
}
#endif

bool cpuCanAvx2Fma() {
  static const bool yes = cpuHasAvx2Fma();
  return yes;
}

GemmKernel chooseKernel() {
  const char* env = std::getenv("SNGNN2D_GEMM");
  if (env != nullptr && std::strcmp(env, "generic") == 0) return GemmKernel::Generic;
  return cpuCanAvx2Fma() ? GemmKernel::Avx2Fma : GemmKernel::Generic;
}

}  // namespace

GemmKernel activeGemmKernel() {
  static const GemmKernel kernel = chooseKernel();
  return kernel;
}

const char* toString(GemmKernel kernel) {
  return kernel == GemmKernel::Avx2Fma ? "avx2+fma" : "generic (Eigen)";
}

void gemmWith(GemmKernel kernel, int m, int n, int k, const float* a, int lda, const float* b,
              int ldb, float* c, int ldc, bool accumulate) {
  if (m <= 0 || n <= 0) return;
#ifdef SNGNN2D_HAVE_AVX2_KERNEL
  if (kernel == GemmKernel::Avx2Fma && cpuCanAvx2Fma()) {
    gemmAvx2(m, n, k, a, lda, b, ldb, c, ldc, accumulate);
    return;
  }
#endif
  (void)kernel;
  gemmGeneric(m, n, k, a, lda, b, ldb, c, ldc, accumulate);
}

void gemm(int m, int n, int k, const float* a, int lda, const float* b, int ldb, float* c, int ldc,
          bool accumulate) {
  gemmWith(activeGemmKernel(), m, n, k, a, lda, b, ldb, c, ldc, accumulate);
}

}  // namespace sngnn2d
