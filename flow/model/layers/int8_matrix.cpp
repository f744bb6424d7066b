// int8_matrix.cpp — quantizing, packing and the int8 matrix-vector product (see int8_matrix.h).
//
// Layout: segment after segment, each its panels of 64 rows in turn, each panel its column pairs in
// turn; a pair is 64 x 2 int8 with a row's two weights side by side. A 32-bit lane of a vector
// register then holds one row's pair, which is what VNNI's vpdpwssd (and AVX2's vpmaddwd) multiply
// with a broadcast pair of 16-bit x values and add: one row's two products per lane.
//
// Kernels: portable C++, AVX2 and AVX-512 VNNI, each compiled when the target has its instructions;
// all are exact integer sums, so they agree bit for bit.
#include "flow/model/layers/int8_matrix.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__AVX2__) && defined(__FMA__)
#define FLOWSTEP_INT8_AVX2 1
#include <immintrin.h>
#endif
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512VNNI__)
#define FLOWSTEP_INT8_VNNI 1
#endif

namespace flow {
namespace {

constexpr int kP = Int8Matrix::kPanelRows;
constexpr int kPairBytes = 2 * kP;
constexpr int kMaxPairs = Int8Matrix::kSegmentColumns / 2;

// Each kernel: out[r] = fma(float(acc[r]), scale[r], out[r]) for the panel's kP rows, acc being the
// int32 dot products with one segment's x pairs. An fma rounds once wherever it runs, so the float
// step too gives the same bits in every kernel.
void panel_portable(const int8_t* w, int pairs, const int32_t* x, const float* scale, float* out) {
  int32_t acc[kP] = {};
  for (int c = 0; c < pairs; ++c, w += kPairBytes) {
    const int32_t x0 = int16_t(x[c] & 0xffff), x1 = int16_t(uint32_t(x[c]) >> 16);
    for (int r = 0; r < kP; ++r) acc[r] += int32_t(w[2 * r]) * x0 + int32_t(w[2 * r + 1]) * x1;
  }
  for (int r = 0; r < kP; ++r) out[r] = std::fma(float(acc[r]), scale[r], out[r]);
}

#ifdef FLOWSTEP_INT8_AVX2
void panel_avx2(const int8_t* w, int pairs, const int32_t* x, const float* scale, float* out) {
  __m256i sum[8];  // 8 rows each
  for (__m256i& s : sum) s = _mm256_setzero_si256();
  for (int c = 0; c < pairs; ++c, w += kPairBytes) {
    const __m256i xc = _mm256_set1_epi32(x[c]);
    for (int k = 0; k < 8; ++k) {
      const __m256i q = _mm256_cvtepi8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(w + 16 * k)));
      sum[k] = _mm256_add_epi32(sum[k], _mm256_madd_epi16(q, xc));
    }
  }
  for (int k = 0; k < 8; ++k) {
    const __m256 v =
        _mm256_fmadd_ps(_mm256_cvtepi32_ps(sum[k]), _mm256_loadu_ps(scale + 8 * k), _mm256_loadu_ps(out + 8 * k));
    _mm256_storeu_ps(out + 8 * k, v);
  }
}
#endif

#ifdef FLOWSTEP_INT8_VNNI
void panel_vnni(const int8_t* w, int pairs, const int32_t* x, const float* scale, float* out) {
  // Two pairs per iteration into two sets of four accumulators (16 rows each): eight chains.
  __m512i a[4], b[4];
  for (int k = 0; k < 4; ++k) a[k] = b[k] = _mm512_setzero_si512();
  auto widen = [](const int8_t* p) {
    return _mm512_cvtepi8_epi16(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(p)));
  };
  int c = 0;
  for (; c + 1 < pairs; c += 2, w += 2 * kPairBytes) {
    const __m512i x0 = _mm512_set1_epi32(x[c]), x1 = _mm512_set1_epi32(x[c + 1]);
    for (int k = 0; k < 4; ++k) a[k] = _mm512_dpwssd_epi32(a[k], widen(w + 32 * k), x0);
    for (int k = 0; k < 4; ++k) b[k] = _mm512_dpwssd_epi32(b[k], widen(w + kPairBytes + 32 * k), x1);
  }
  if (c < pairs) {
    const __m512i x0 = _mm512_set1_epi32(x[c]);
    for (int k = 0; k < 4; ++k) a[k] = _mm512_dpwssd_epi32(a[k], widen(w + 32 * k), x0);
  }
  for (int k = 0; k < 4; ++k) {
    // (The masked form: GCC 12's plain _mm512_cvtepi32_ps warns of its own undefined source.)
    const __m512 sums = _mm512_mask_cvtepi32_ps(_mm512_setzero_ps(), 0xffff, _mm512_add_epi32(a[k], b[k]));
    _mm512_storeu_ps(out + 16 * k,
                     _mm512_fmadd_ps(sums, _mm512_loadu_ps(scale + 16 * k), _mm512_loadu_ps(out + 16 * k)));
  }
}
#endif

using PanelKernel = void (*)(const int8_t*, int, const int32_t*, const float*, float*);

PanelKernel panel_kernel(Int8Kernel kernel) {
  switch (kernel) {
#ifdef FLOWSTEP_INT8_VNNI
    case Int8Kernel::Avx512Vnni:
      return panel_vnni;
#endif
#ifdef FLOWSTEP_INT8_AVX2
    case Int8Kernel::Avx2:
      return panel_avx2;
#endif
    case Int8Kernel::Portable:
      return panel_portable;
    default:
      return nullptr;
  }
}

// The largest |x| a segment of `cols` columns may round to, so that no int32 sum can overflow.
float segment_levels(int cols) {
  return float(std::min<int64_t>(32767, std::numeric_limits<int32_t>::max() / (127 * int64_t(2 * ((cols + 1) / 2)))));
}

size_t panel_count(const Int8Matrix& m) { return size_t((m.rows + kP - 1) / kP); }

}  // namespace

const char* int8_kernel_name(Int8Kernel kernel) {
  switch (kernel) {
    case Int8Kernel::Portable:
      return "portable";
    case Int8Kernel::Avx2:
      return "AVX2";
    case Int8Kernel::Avx512Vnni:
      return "AVX-512 VNNI";
  }
  return "?";
}

bool available(Int8Kernel kernel) { return panel_kernel(kernel) != nullptr; }

Int8Kernel best_int8_kernel() {
  for (Int8Kernel k : {Int8Kernel::Avx512Vnni, Int8Kernel::Avx2})
    if (available(k)) return k;
  return Int8Kernel::Portable;
}

void quantize_rows(Eigen::Ref<Eigen::MatrixXf> block, Eigen::Ref<Eigen::VectorXf> scale) {
  for (Eigen::Index r = 0; r < block.rows(); ++r) {
    const float largest = block.cols() ? block.row(r).cwiseAbs().maxCoeff() : 0.0f;
    scale[r] = largest > 0 ? largest / 127.0f : 1.0f;
    for (Eigen::Index j = 0; j < block.cols(); ++j) block(r, j) = int8_level(block(r, j), scale[r]) * scale[r];
  }
}

Int8Matrix pack_int8(const Eigen::MatrixXf& m, const std::vector<int>& block_starts, const Eigen::MatrixXf& scales) {
  Int8Matrix q;
  q.rows = int(m.rows());
  q.cols = int(m.cols());
  q.blocks = int(block_starts.size());
  for (int b = 0; b < q.blocks; ++b) {  // segments: each block cut into pieces of at most kSegmentColumns
    const int end = b + 1 < q.blocks ? block_starts[size_t(b) + 1] : q.cols;
    for (int first = block_starts[size_t(b)]; first < end; first += Int8Matrix::kSegmentColumns) {
      const int cols = std::min(Int8Matrix::kSegmentColumns, end - first);
      q.segments.push_back({first, cols, b, q.pairs});
      q.pairs += (cols + 1) / 2;
    }
  }
  const size_t panels = panel_count(q);
  q.panels.assign(panels * size_t(q.pairs) * kPairBytes, 0);
  q.scales.assign(panels * size_t(q.blocks) * kP, 0.0f);
  for (int row = 0; row < q.rows; ++row) {
    const size_t p = size_t(row / kP), r = size_t(row % kP);
    for (int b = 0; b < q.blocks; ++b) q.scales[(p * size_t(q.blocks) + size_t(b)) * kP + r] = scales(row, b);
    for (const Int8Matrix::Segment& s : q.segments) {
      int8_t* segment = q.panels.data() + size_t(s.pair_offset) * panels * kPairBytes;
      const int pairs = (s.cols + 1) / 2;
      for (int j = 0; j < s.cols; ++j) {
        const float level = int8_level(m(row, s.first + j), scales(row, s.block));
        segment[(p * size_t(pairs) + size_t(j / 2)) * kPairBytes + 2 * r + size_t(j % 2)] = int8_t(level);
      }
    }
  }
  return q;
}

void multiply(const Int8Matrix& m, const float* x, float* y, Int8Kernel kernel) {
  const PanelKernel panel = panel_kernel(kernel);
  const size_t panels = panel_count(m);
  std::fill(y, y + m.rows, 0.0f);
  alignas(64) int16_t x_levels[2 * kMaxPairs + 1];
  alignas(64) int32_t x_pairs[kMaxPairs];
  alignas(64) float scale[kP], tail[kP];
  for (const Int8Matrix::Segment& s : m.segments) {
    const float* xs = x + s.first;
    const Eigen::Map<const Eigen::ArrayXf> segment(xs, s.cols);
    if ((segment * 0.0f).sum() != 0.0f) {  // NaN or infinity: x * 0 is NaN for those alone
      std::fill(y, y + m.rows, std::numeric_limits<float>::quiet_NaN());
      return;
    }
    const float largest = segment.abs().maxCoeff();
    if (largest == 0.0f) continue;
    // 16-bit fixed point, x = x_scale * level, rounded half away from zero (a loop that vectorizes).
    const float levels = segment_levels(s.cols), x_scale = largest / levels, to_level = levels / largest;
    const int pairs = (s.cols + 1) / 2;
    for (int j = 0; j < s.cols; ++j) {
      const float v = xs[j] * to_level;
      x_levels[j] = int16_t(v + std::copysign(0.5f, v));
    }
    x_levels[s.cols] = 0;                                             // the padding column of an odd segment
    std::memcpy(x_pairs, x_levels, sizeof(int32_t) * size_t(pairs));  // little-endian: column 2c low
    const int8_t* w = m.panels.data() + size_t(s.pair_offset) * panels * kPairBytes;
    for (size_t p = 0; p < panels; ++p, w += size_t(pairs) * kPairBytes) {
      const float* row_scale = m.scales.data() + (p * size_t(m.blocks) + size_t(s.block)) * kP;
      for (int r = 0; r < kP; ++r) scale[r] = row_scale[r] * x_scale;
      const int row = int(p) * kP, count = std::min(kP, m.rows - row);
      if (count == kP) {
        panel(w, pairs, x_pairs, scale, y + row);
      } else {  // the last, partial panel: its padding rows must not be written past y's end
        std::fill(std::copy(y + row, y + row + count, tail), tail + kP, 0.0f);
        panel(w, pairs, x_pairs, scale, tail);
        std::copy(tail, tail + count, y + row);
      }
    }
  }
}

void multiply(const Int8Matrix& m, const float* x, float* y) {
  static const Int8Kernel best = best_int8_kernel();
  multiply(m, x, y, best);
}

}  // namespace flow
