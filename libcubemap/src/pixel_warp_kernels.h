#pragma once

// Bilinear sampling kernels behind PixelWarp (internal header).

#include <cstddef>
#include <cstdint>
#include <vector>

namespace cubemap::detail {

/// Samples `count` output pixels: output k takes source pixel index[k] (and its right,
/// lower and lower-right neighbours, `step` bytes per row) weighted by fx[k], fy[k] / 256.
template <int kChannels>
void bilinear_scalar(const uint8_t* src, size_t step, const uint32_t* index, const uint8_t* fx,
                     const uint8_t* fy, int count, uint8_t* out) {
  for (int k = 0; k < count; ++k, out += kChannels) {
    const uint8_t* p = src + static_cast<size_t>(index[k]) * kChannels;
    const int wx = fx[k], wy = fy[k];
    for (int c = 0; c < kChannels; ++c) {
      const int p00 = p[c], p01 = p[c + kChannels];
      const int p10 = p[c + step], p11 = p[c + step + kChannels];
      const int top = (p00 << 8) + (p01 - p00) * wx;
      const int bottom = (p10 << 8) + (p11 - p10) * wx;
      out[c] = static_cast<uint8_t>(((top << 8) + (bottom - top) * wy + (1 << 15)) >> 16);
    }
  }
}

/// Writes a gray width x height image as (height - 1) x width words: word y * width + x holds
/// pixel (x, y) in its low byte and pixel (x, y + 1) in its high byte. Two extra words at the
/// end keep a 32-bit read at the last sample inside the buffer.
void interleave_row_pairs(const uint8_t* gray, int width, int height,
                          std::vector<uint16_t>& paired);

/// bilinear_scalar<1> on row-paired words: the 32-bit read at word index[k] holds p00, p10,
/// p01, p11 in its bytes.
using PairedRowsKernel = void (*)(const uint16_t* paired, const uint32_t* index, const uint8_t* fx,
                                  const uint8_t* fy, int count, uint8_t* out);

/// The fastest paired-rows kernel this processor runs (AVX2 gathers where available); all
/// give the same results as bilinear_scalar<1>.
PairedRowsKernel best_paired_rows_kernel();

}  // namespace cubemap::detail
