#include "cubemap_slam/features/orb_descriptor.h"

#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <utility>
#include <vector>

namespace cubemap_slam {
namespace {

// Half-width of the orientation disc on each row offset 0..15: the pixels with
// u^2 + v^2 <= r^2 + r, a disc symmetric under swapping u and v (the one OpenCV's ORB uses).
const std::array<int, kOrientationRadius + 1>& disc_half_widths() {
  static const std::array<int, kOrientationRadius + 1> widths = [] {
    std::array<int, kOrientationRadius + 1> w{};
    constexpr int kLimit = kOrientationRadius * kOrientationRadius + kOrientationRadius;
    for (int v = 0; v <= kOrientationRadius; ++v) {
      int u = 0;
      while ((u + 1) * (u + 1) + v * v <= kLimit) ++u;
      w[v] = u;
    }
    return w;
  }();
  return widths;
}

constexpr int kSmoothRadius = 3;
// OpenCV's 7-tap Gaussian of sigma 2 in 8-bit fixed point (sum 256).
constexpr int kSmoothWeights[2 * kSmoothRadius + 1] = {18, 34, 49, 54, 49, 34, 18};

// The kernels are compiled twice, for plain x86-64 (the build's target) and for AVX2, and
// chosen at run time by the CPU (a function pointer, not an ifunc: ifunc resolvers run before
// ThreadSanitizer's runtime is up).

// One row of the horizontal pass: exact 16-bit sums of a row padded by 3 on either side.
__attribute__((always_inline)) inline void smooth_row_body(const uint8_t* __restrict p,
                                                           uint16_t* __restrict out, int width) {
  constexpr const int* w = kSmoothWeights;
  for (int x = 0; x < width; ++x) {
    out[x] = static_cast<uint16_t>(w[0] * (p[x] + p[x + 6]) + w[1] * (p[x + 1] + p[x + 5]) +
                                   w[2] * (p[x + 2] + p[x + 4]) + w[3] * p[x + 3]);
  }
}

// One row of the vertical pass over seven rows of horizontal sums: each term scaled by
// weight / 256 with a 16-bit high multiply, the sum rounded once (off from the exact sum by
// less than 7 / 256 of a level).
__attribute__((always_inline)) inline void smooth_column_body(const uint16_t* const* rows,
                                                              uint8_t* __restrict out, int width) {
  const uint16_t* __restrict r0 = rows[0];
  const uint16_t* __restrict r1 = rows[1];
  const uint16_t* __restrict r2 = rows[2];
  const uint16_t* __restrict r3 = rows[3];
  const uint16_t* __restrict r4 = rows[4];
  const uint16_t* __restrict r5 = rows[5];
  const uint16_t* __restrict r6 = rows[6];
  constexpr uint32_t w0 = kSmoothWeights[0] << 8, w1 = kSmoothWeights[1] << 8,
                     w2 = kSmoothWeights[2] << 8, w3 = kSmoothWeights[3] << 8;
  auto term = [](uint16_t value, uint32_t weight) {
    return static_cast<uint16_t>((static_cast<uint32_t>(value) * weight) >> 16);
  };
  for (int x = 0; x < width; ++x) {
    const uint16_t sum = static_cast<uint16_t>(term(r0[x], w0) + term(r1[x], w1) + term(r2[x], w2) +
                                               term(r3[x], w3) + term(r4[x], w2) + term(r5[x], w1) +
                                               term(r6[x], w0));
    out[x] = static_cast<uint8_t>((sum + 128u) >> 8);
  }
}

void smooth_row_plain(const uint8_t* p, uint16_t* out, int width) {
  smooth_row_body(p, out, width);
}
__attribute__((target("avx2"))) void smooth_row_avx2(const uint8_t* p, uint16_t* out, int width) {
  smooth_row_body(p, out, width);
}
void smooth_column_plain(const uint16_t* const* rows, uint8_t* out, int width) {
  smooth_column_body(rows, out, width);
}
__attribute__((target("avx2"))) void smooth_column_avx2(const uint16_t* const* rows, uint8_t* out,
                                                        int width) {
  smooth_column_body(rows, out, width);
}

struct SmoothKernels {
  void (*row)(const uint8_t*, uint16_t*, int);
  void (*column)(const uint16_t* const*, uint8_t*, int);
};
const SmoothKernels& smooth_kernels() {
  static const SmoothKernels kernels = __builtin_cpu_supports("avx2")
                                           ? SmoothKernels{&smooth_row_avx2, &smooth_column_avx2}
                                           : SmoothKernels{&smooth_row_plain, &smooth_column_plain};
  return kernels;
}

}  // namespace

void smooth_for_descriptors(const cv::Mat& image, cv::Mat& smoothed) {
  CV_Assert(image.type() == CV_8UC1);
  // Separable: rows into exact 16-bit sums, then columns. Borders reflect (101).
  constexpr int r = kSmoothRadius;
  const int width = image.cols, height = image.rows;
  cv::Mat output(height, width, CV_8UC1);
  if (width <= r || height <= r) {
    cv::GaussianBlur(image, output, cv::Size(7, 7), 2.0, 2.0, cv::BORDER_REFLECT_101);
    smoothed = output;
    return;
  }
  const SmoothKernels& kernels = smooth_kernels();
  std::vector<uint8_t> padded(static_cast<size_t>(width) + 2 * r);
  cv::Mat sums(height, width, CV_16UC1);
  for (int y = 0; y < height; ++y) {
    const uint8_t* in = image.ptr<uint8_t>(y);
    std::copy(in, in + width, padded.begin() + r);
    for (int i = 1; i <= r; ++i) {
      padded[r - i] = in[i];
      padded[r + width - 1 + i] = in[width - 1 - i];
    }
    kernels.row(padded.data(), sums.ptr<uint16_t>(y), width);
  }
  const uint16_t* rows[2 * r + 1];
  for (int y = 0; y < height; ++y) {
    for (int k = -r; k <= r; ++k) {
      int row = y + k;
      if (row < 0) row = -row;
      if (row >= height) row = 2 * (height - 1) - row;
      rows[k + r] = sums.ptr<uint16_t>(row);
    }
    kernels.column(rows, output.ptr<uint8_t>(y), width);
  }
  smoothed = output;
}

float intensity_centroid_angle(const cv::Mat& image, int x, int y) {
  const std::array<int, kOrientationRadius + 1>& half = disc_half_widths();
  const int step = static_cast<int>(image.step1());
  const uint8_t* centre = image.ptr<uint8_t>(y) + x;
  int m10 = 0;
  for (int u = -kOrientationRadius; u <= kOrientationRadius; ++u) m10 += u * centre[u];
  int m01 = 0;
  for (int v = 1; v <= kOrientationRadius; ++v) {
    // Rows +v and -v together: their sum weighs x, their difference weighs y.
    const uint8_t* below = centre + v * step;
    const uint8_t* above = centre - v * step;
    int difference = 0;
    for (int u = -half[v]; u <= half[v]; ++u) {
      difference += below[u] - above[u];
      m10 += u * (below[u] + above[u]);
    }
    m01 += v * difference;
  }
  float angle = static_cast<float>(std::atan2(static_cast<double>(m01), static_cast<double>(m10)) *
                                   (180.0 / CV_PI));
  if (angle < 0.0f) angle += 360.0f;
  if (angle >= 360.0f) angle -= 360.0f;
  return angle;
}

namespace {

// A test's offset (u, v) turned by the angle whose cosine and sine are c, s and rounded to a
// pixel as OpenCV's ORB rounds it: column u c - v s, row u s + v c.
std::pair<int, int> turned(int u, int v, float c, float s) {
  const float fu = static_cast<float>(u), fv = static_cast<float>(v);
  return {cvRound(fu * c - fv * s), cvRound(fu * s + fv * c)};
}

// The 32 bytes of a descriptor from test k's outcome, bit k % 8 of byte k / 8.
template <typename Test>
void pack_tests(const Test& first_is_darker, uint8_t out[32]) {
  for (int byte = 0; byte < 32; ++byte) {
    uint8_t value = 0;
    for (int bit = 0; bit < 8; ++bit)
      value |= static_cast<uint8_t>(first_is_darker(byte * 8 + bit) << bit);
    out[byte] = value;
  }
}

}  // namespace

void describe_orb(const cv::Mat& smoothed, float x, float y, float angle_degrees,
                  const OrbPattern& pattern, uint8_t out[32]) {
  const float radians = angle_degrees * static_cast<float>(CV_PI / 180.0);
  const float c = std::cos(radians), s = std::sin(radians);
  const int step = static_cast<int>(smoothed.step1());
  const uint8_t* centre = smoothed.ptr<uint8_t>(cvRound(y)) + cvRound(x);
  auto at = [&](int u, int v) {
    const auto [dx, dy] = turned(u, v, c, s);
    return centre[dy * step + dx];
  };
  pack_tests(
      [&](int k) {
        const OrbTestPair& t = pattern[k];
        return at(t.x1, t.y1) < at(t.x2, t.y2);
      },
      out);
}

RotatedOrbPattern::RotatedOrbPattern(const OrbPattern& pattern) {
  offsets_.resize(static_cast<size_t>(kBins) * 512);
  for (int bin = 0; bin < kBins; ++bin) {
    const float radians = static_cast<float>(bin * (2.0 * CV_PI / kBins));
    const float c = std::cos(radians), s = std::sin(radians);
    auto turn = [&](int u, int v) {
      const auto [dx, dy] = turned(u, v, c, s);
      return Offset{static_cast<int8_t>(dx), static_cast<int8_t>(dy)};
    };
    Offset* row = &offsets_[static_cast<size_t>(bin) * 512];
    for (int k = 0; k < 256; ++k) {
      row[2 * k] = turn(pattern[k].x1, pattern[k].y1);
      row[2 * k + 1] = turn(pattern[k].x2, pattern[k].y2);
    }
  }
}

void RotatedOrbPattern::describe(const cv::Mat& smoothed, int x, int y, float angle_degrees,
                                 uint8_t out[32]) const {
  int bin = static_cast<int>(std::lround(angle_degrees * (kBins / 360.0))) % kBins;
  if (bin < 0) bin += kBins;
  const Offset* row = &offsets_[static_cast<size_t>(bin) * 512];
  const int step = static_cast<int>(smoothed.step1());
  const uint8_t* centre = smoothed.ptr<uint8_t>(y) + x;
  pack_tests(
      [&](int k) {
        const Offset a = row[2 * k], b = row[2 * k + 1];
        return centre[a.dy * step + a.dx] < centre[b.dy * step + b.dx];
      },
      out);
}

}  // namespace cubemap_slam
