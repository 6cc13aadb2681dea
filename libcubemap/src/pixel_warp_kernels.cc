#include "pixel_warp_kernels.h"

#include <cstring>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#include <immintrin.h>
#define CUBEMAP_HAVE_AVX2_KERNEL 1
#endif

namespace cubemap::detail {
namespace {

inline uint8_t blend(uint32_t quad, int wx, int wy) {
  const int p00 = quad & 0xff, p10 = (quad >> 8) & 0xff;
  const int p01 = (quad >> 16) & 0xff, p11 = quad >> 24;
  const int top = (p00 << 8) + (p01 - p00) * wx;
  const int bottom = (p10 << 8) + (p11 - p10) * wx;
  return static_cast<uint8_t>(((top << 8) + (bottom - top) * wy + (1 << 15)) >> 16);
}

void bilinear_paired_scalar(const uint16_t* paired, const uint32_t* index, const uint8_t* fx,
                            const uint8_t* fy, int count, uint8_t* out) {
  for (int k = 0; k < count; ++k) {
    uint32_t quad;
    std::memcpy(&quad, paired + index[k], 4);
    out[k] = blend(quad, fx[k], fy[k]);
  }
}

#ifdef CUBEMAP_HAVE_AVX2_KERNEL
// Eight 32-bit reads assembled into a vector in registers. On the AMD EPYC cores measured
// here, plain loads are 3.5x faster than vpgatherdd (see docs/benchmarks.md).
__attribute__((target("avx2"))) inline __m256i load_quads(const uint16_t* paired,
                                                          const uint32_t* index) {
  uint32_t q[8];
  for (int i = 0; i < 8; ++i) std::memcpy(&q[i], paired + index[i], 4);
  return _mm256_setr_epi32(static_cast<int>(q[0]), static_cast<int>(q[1]), static_cast<int>(q[2]),
                           static_cast<int>(q[3]), static_cast<int>(q[4]), static_cast<int>(q[5]),
                           static_cast<int>(q[6]), static_cast<int>(q[7]));
}

// Eight output pixels per step.
__attribute__((target("avx2"))) void bilinear_paired_avx2(const uint16_t* paired,
                                                          const uint32_t* index, const uint8_t* fx,
                                                          const uint8_t* fy, int count,
                                                          uint8_t* out) {
  const __m256i low_byte = _mm256_set1_epi32(0xff);
  const __m256i half = _mm256_set1_epi32(1 << 15);
  int k = 0;
  for (; k + 8 <= count; k += 8) {
    const __m256i quad = load_quads(paired, index + k);
    const __m256i wx =
        _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(fx + k)));
    const __m256i wy =
        _mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(fy + k)));
    const __m256i p00 = _mm256_and_si256(quad, low_byte);
    const __m256i p10 = _mm256_and_si256(_mm256_srli_epi32(quad, 8), low_byte);
    const __m256i p01 = _mm256_and_si256(_mm256_srli_epi32(quad, 16), low_byte);
    const __m256i p11 = _mm256_srli_epi32(quad, 24);
    const __m256i top = _mm256_add_epi32(_mm256_slli_epi32(p00, 8),
                                         _mm256_mullo_epi32(_mm256_sub_epi32(p01, p00), wx));
    const __m256i bottom = _mm256_add_epi32(_mm256_slli_epi32(p10, 8),
                                            _mm256_mullo_epi32(_mm256_sub_epi32(p11, p10), wx));
    const __m256i value = _mm256_srli_epi32(
        _mm256_add_epi32(_mm256_add_epi32(_mm256_slli_epi32(top, 8),
                                          _mm256_mullo_epi32(_mm256_sub_epi32(bottom, top), wy)),
                         half),
        16);
    const __m256i words = _mm256_packus_epi32(value, value);
    const __m256i bytes = _mm256_packus_epi16(words, words);
    const uint32_t first = static_cast<uint32_t>(_mm256_extract_epi32(bytes, 0));
    const uint32_t second = static_cast<uint32_t>(_mm256_extract_epi32(bytes, 4));
    std::memcpy(out + k, &first, 4);
    std::memcpy(out + k + 4, &second, 4);
  }
  bilinear_paired_scalar(paired, index + k, fx + k, fy + k, count - k, out + k);
}
#endif

}  // namespace

void interleave_row_pairs(const uint8_t* gray, int width, int height,
                          std::vector<uint16_t>& paired) {
  const size_t words = static_cast<size_t>(height - 1) * width;
  paired.resize(words + 2);
  for (int y = 0; y + 1 < height; ++y) {
    const uint8_t* top = gray + static_cast<size_t>(y) * width;
    const uint8_t* bottom = top + width;
    uint16_t* dst = paired.data() + static_cast<size_t>(y) * width;
    for (int x = 0; x < width; ++x) dst[x] = static_cast<uint16_t>(top[x] | (bottom[x] << 8));
  }
  paired[words] = paired[words + 1] = 0;
}

PairedRowsKernel best_paired_rows_kernel() {
#ifdef CUBEMAP_HAVE_AVX2_KERNEL
  static const bool has_avx2 = __builtin_cpu_supports("avx2");
  if (has_avx2) return &bilinear_paired_avx2;
#endif
  return &bilinear_paired_scalar;
}

}  // namespace cubemap::detail
