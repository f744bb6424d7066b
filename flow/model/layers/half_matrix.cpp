// half_matrix.cpp — packing and the float16 matrix-vector product (see half_matrix.h).
//
// Kernels: portable C++, AVX2 + F16C (8 lanes) and AVX-512 (16 lanes), each compiled when the
// target has its instructions (-march=native, the default build, picks all this CPU has). All widen
// the halves exactly and accumulate in float32.
#include "flow/model/layers/half_matrix.h"

#include "flow/core/half.h"

#include <algorithm>
#include <cstring>

#if defined(__AVX2__) && defined(__F16C__) && defined(__FMA__)
#define FLOWSTEP_HALF_AVX2 1
#include <immintrin.h>
#endif
#if defined(__AVX512F__)
#define FLOWSTEP_HALF_AVX512 1
#endif

namespace flow {
namespace {

constexpr int kP = HalfMatrix::kPanelRows;

// Each kernel: one panel's kP sums over all `cols` columns into out[0 .. kP).
void panel_portable(const uint16_t* w, int cols, const float* x, float* out) {
  std::fill(out, out + kP, 0.0f);
  for (int j = 0; j < cols; ++j, w += kP)
    for (int r = 0; r < kP; ++r) out[r] += half_to_float(w[r]) * x[j];
}

#ifdef FLOWSTEP_HALF_AVX2
void panel_avx2(const uint16_t* w, int cols, const float* x, float* out) {
  __m256 acc[8];  // eight independent FMA chains cover the FMA latency
  for (__m256& a : acc) a = _mm256_setzero_ps();
  for (int j = 0; j < cols; ++j, w += kP) {
    const __m256 xj = _mm256_set1_ps(x[j]);
    for (int k = 0; k < 8; ++k) {
      const __m128i h = _mm_loadu_si128(reinterpret_cast<const __m128i*>(w + 8 * k));
      acc[k] = _mm256_fmadd_ps(_mm256_cvtph_ps(h), xj, acc[k]);
    }
  }
  for (int k = 0; k < 8; ++k) _mm256_storeu_ps(out + 8 * k, acc[k]);
}
#endif

#ifdef FLOWSTEP_HALF_AVX512
void panel_avx512(const uint16_t* w, int cols, const float* x, float* out) {
  // Two columns per iteration into two sets of four accumulators: eight independent FMA chains.
  __m512 a[4], b[4];
  for (int k = 0; k < 4; ++k) a[k] = b[k] = _mm512_setzero_ps();
  auto widen = [](const uint16_t* p) {
    return _mm512_cvtph_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
  };
  int j = 0;
  for (; j + 1 < cols; j += 2, w += 2 * kP) {
    const __m512 x0 = _mm512_set1_ps(x[j]), x1 = _mm512_set1_ps(x[j + 1]);
    for (int k = 0; k < 4; ++k) a[k] = _mm512_fmadd_ps(widen(w + 16 * k), x0, a[k]);
    for (int k = 0; k < 4; ++k) b[k] = _mm512_fmadd_ps(widen(w + kP + 16 * k), x1, b[k]);
  }
  if (j < cols) {
    const __m512 x0 = _mm512_set1_ps(x[j]);
    for (int k = 0; k < 4; ++k) a[k] = _mm512_fmadd_ps(widen(w + 16 * k), x0, a[k]);
  }
  for (int k = 0; k < 4; ++k) _mm512_storeu_ps(out + 16 * k, _mm512_add_ps(a[k], b[k]));
}
#endif

using PanelKernel = void (*)(const uint16_t*, int, const float*, float*);

PanelKernel panel_kernel(HalfKernel kernel) {
  switch (kernel) {
#ifdef FLOWSTEP_HALF_AVX512
    case HalfKernel::Avx512:
      return panel_avx512;
#endif
#ifdef FLOWSTEP_HALF_AVX2
    case HalfKernel::Avx2:
      return panel_avx2;
#endif
    case HalfKernel::Portable:
      return panel_portable;
    default:
      return nullptr;
  }
}

}  // namespace

const char* kernel_name(HalfKernel kernel) {
  switch (kernel) {
    case HalfKernel::Portable:
      return "portable";
    case HalfKernel::Avx2:
      return "AVX2+F16C";
    case HalfKernel::Avx512:
      return "AVX-512";
  }
  return "?";
}

bool available(HalfKernel kernel) { return panel_kernel(kernel) != nullptr; }

HalfKernel best_half_kernel() {
  for (HalfKernel k : {HalfKernel::Avx512, HalfKernel::Avx2})
    if (available(k)) return k;
  return HalfKernel::Portable;
}

HalfMatrix pack_half(const Eigen::MatrixXf& m) {
  HalfMatrix h;
  h.rows = int(m.rows());
  h.cols = int(m.cols());
  const int panels = (h.rows + kP - 1) / kP;
  h.panels.assign(size_t(panels) * size_t(h.cols) * kP, 0);
  for (int p = 0; p < panels; ++p)
    for (int j = 0; j < h.cols; ++j)
      for (int r = 0; r < kP && p * kP + r < h.rows; ++r)
        h.panels[(size_t(p) * h.cols + j) * kP + r] = float_to_half(m(p * kP + r, j));
  return h;
}

HalfMatrix prepare_half(Eigen::MatrixXf& weight, bool half) {
  if (!half) return {};
  weight = weight.unaryExpr(&round_to_half);
  // Without F16C, widening every weight in C++ costs more than reading the float32 matrix.
  return best_half_kernel() == HalfKernel::Portable ? HalfMatrix{} : pack_half(weight);
}

void multiply(const HalfMatrix& m, const float* x, float* y, HalfKernel kernel) {
  const PanelKernel panel = panel_kernel(kernel);
  alignas(64) float tail[kP];
  for (int p = 0, row = 0; row < m.rows; ++p, row += kP) {
    const uint16_t* w = m.panels.data() + size_t(p) * m.cols * kP;
    if (m.rows - row >= kP) {
      panel(w, m.cols, x, y + row);
    } else {  // the last, partial panel: its padding rows must not be written past y's end
      panel(w, m.cols, x, tail);
      std::memcpy(y + row, tail, sizeof(float) * size_t(m.rows - row));
    }
  }
}

void multiply(const HalfMatrix& m, const float* x, float* y) {
  static const HalfKernel best = best_half_kernel();
  multiply(m, x, y, best);
}

}  // namespace flow
