#include "cubemap_slam/features/orb_descriptor.h"

#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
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

}  // namespace

void smooth_for_descriptors(const cv::Mat& image, cv::Mat& smoothed) {
  CV_Assert(image.type() == CV_8UC1);
  // OpenCV's 7-tap Gaussian of sigma 2 in 8-bit fixed point, separable: rows first into exact
  // 16-bit sums, then columns with one rounding at the end. Borders reflect (101).
  constexpr int kRadius = 3;
  static constexpr int kWeights[2 * kRadius + 1] = {18, 34, 49, 54, 49, 34, 18};  // sum 256
  const int width = image.cols, height = image.rows;
  cv::Mat output(height, width, CV_8UC1);
  if (width <= kRadius || height <= kRadius) {
    cv::GaussianBlur(image, output, cv::Size(7, 7), 2.0, 2.0, cv::BORDER_REFLECT_101);
    smoothed = output;
    return;
  }
  std::vector<uint8_t> padded(static_cast<size_t>(width) + 2 * kRadius);
  cv::Mat rows(height, width, CV_16UC1);
  for (int y = 0; y < height; ++y) {
    const uint8_t* in = image.ptr<uint8_t>(y);
    std::copy(in, in + width, padded.begin() + kRadius);
    for (int i = 1; i <= kRadius; ++i) {
      padded[kRadius - i] = in[i];
      padded[kRadius + width - 1 + i] = in[width - 1 - i];
    }
    uint16_t* out = rows.ptr<uint16_t>(y);
    const uint8_t* p = padded.data();
    for (int x = 0; x < width; ++x) {
      out[x] = static_cast<uint16_t>(kWeights[0] * (p[x] + p[x + 6]) +
                                     kWeights[1] * (p[x + 1] + p[x + 5]) +
                                     kWeights[2] * (p[x + 2] + p[x + 4]) + kWeights[3] * p[x + 3]);
    }
  }
  const uint16_t* source[2 * kRadius + 1];
  for (int y = 0; y < height; ++y) {
    for (int k = -kRadius; k <= kRadius; ++k) {
      int r = y + k;
      if (r < 0) r = -r;
      if (r >= height) r = 2 * (height - 1) - r;
      source[k + kRadius] = rows.ptr<uint16_t>(r);
    }
    uint8_t* out = output.ptr<uint8_t>(y);
    // Each row term scaled by weight / 256 with a 16-bit high multiply (what SSE2 has), the
    // sum rounded once: off from the exact sum by less than 7 / 256 of a level.
    for (int x = 0; x < width; ++x) {
      uint16_t sum = 0;
      for (int k = 0; k < 2 * kRadius + 1; ++k)
        sum = static_cast<uint16_t>(
            sum + ((static_cast<uint32_t>(source[k][x]) * (kWeights[k] << 8)) >> 16));
      out[x] = static_cast<uint8_t>((sum + 128u) >> 8);
    }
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

void describe_orb(const cv::Mat& smoothed, float x, float y, float angle_degrees,
                  const OrbPattern& pattern, uint8_t out[32]) {
  const float radians = angle_degrees * static_cast<float>(CV_PI / 180.0);
  const float c = std::cos(radians), s = std::sin(radians);
  const int step = static_cast<int>(smoothed.step1());
  const uint8_t* centre = smoothed.ptr<uint8_t>(cvRound(y)) + cvRound(x);
  // The offset (u, v) turned by the angle: column u c - v s, row u s + v c.
  auto at = [&](int u, int v) {
    const float fu = static_cast<float>(u), fv = static_cast<float>(v);
    return centre[cvRound(fu * s + fv * c) * step + cvRound(fu * c - fv * s)];
  };
  for (int byte = 0; byte < 32; ++byte) {
    uint8_t value = 0;
    for (int bit = 0; bit < 8; ++bit) {
      const OrbTestPair& t = pattern[byte * 8 + bit];
      value |= static_cast<uint8_t>((at(t.x1, t.y1) < at(t.x2, t.y2)) << bit);
    }
    out[byte] = value;
  }
}

RotatedOrbPattern::RotatedOrbPattern(const OrbPattern& pattern) {
  offsets_.resize(static_cast<size_t>(kBins) * 512);
  for (int bin = 0; bin < kBins; ++bin) {
    const float radians = static_cast<float>(bin * (2.0 * CV_PI / kBins));
    const float c = std::cos(radians), s = std::sin(radians);
    auto turn = [&](int u, int v) {
      const float fu = static_cast<float>(u), fv = static_cast<float>(v);
      return Offset{static_cast<int8_t>(cvRound(fu * c - fv * s)),
                    static_cast<int8_t>(cvRound(fu * s + fv * c))};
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
  for (int byte = 0; byte < 32; ++byte) {
    uint8_t value = 0;
    for (int bit = 0; bit < 8; ++bit) {
      const Offset a = row[2 * (byte * 8 + bit)];
      const Offset b = row[2 * (byte * 8 + bit) + 1];
      value |=
          static_cast<uint8_t>((centre[a.dy * step + a.dx] < centre[b.dy * step + b.dx]) << bit);
    }
    out[byte] = value;
  }
}

}  // namespace cubemap_slam
