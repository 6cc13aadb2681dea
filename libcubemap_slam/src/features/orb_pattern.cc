#include "cubemap_slam/features/orb_pattern.h"

#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>
#include <stdexcept>
#include <vector>

#include "cubemap_slam/features/orb_descriptor.h"

namespace cubemap_slam {
namespace {

// The probe image: wide enough that the keypoint at its centre passes ORB's border filter
// (31 px) with the whole smoothed patch inside.
constexpr int kProbeSize = 96;
constexpr int kProbeCentre = kProbeSize / 2;
// Step positions swept: the tests lie within 15 px of the keypoint; ORB's 7 x 7 smoothing
// widens a step to the four pixels on either side.
constexpr int kSweepMin = -22;
constexpr int kSweepMax = 22;

using Bright = std::function<bool(int dx, int dy)>;

class Prober {
 public:
  Prober() : orb_(cv::ORB::create(10, 1.2f, 1)) {}

  // Descriptor of the centre keypoint (angle 0) on a black image whose bright (255) pixels are
  // those where `bright` holds, at offsets from the centre.
  std::array<bool, 256> bits(const Bright& bright) {
    cv::Mat image(kProbeSize, kProbeSize, CV_8UC1);
    for (int y = 0; y < kProbeSize; ++y)
      for (int x = 0; x < kProbeSize; ++x)
        image.at<uint8_t>(y, x) = bright(x - kProbeCentre, y - kProbeCentre) ? 255 : 0;
    std::vector<cv::KeyPoint> keypoints{cv::KeyPoint(
        static_cast<float>(kProbeCentre), static_cast<float>(kProbeCentre), 31.0f, 0.0f, 1.0f, 0)};
    cv::Mat descriptor;
    orb_->compute(image, keypoints, descriptor);
    if (keypoints.size() != 1 || descriptor.cols != 32)
      throw std::runtime_error("orb_pattern: OpenCV's ORB dropped the probe keypoint");
    std::array<bool, 256> out{};
    for (int k = 0; k < 256; ++k) out[k] = (descriptor.at<uint8_t>(0, k / 8) >> (k % 8)) & 1;
    return out;
  }

 private:
  cv::Ptr<cv::ORB> orb_;
};

// Along one axis, for every test: the smaller and the larger of its two coordinates and which
// point holds the smaller (or that they are equal). A step "bright where coordinate >= t",
// smoothed, rises strictly over t-4..t+3 and is flat elsewhere, so a test whose first point has
// the smaller coordinate a and the second the larger b reads 1 exactly for t in [a-2, b+3];
// the mirrored step does the same for tests whose first point is the larger one.
struct AxisReading {
  int low = 0, high = 0;
  int order = 0;  ///< -1: first point smaller, +1: first larger, 0: equal (low/high unknown)
};

std::array<AxisReading, 256> read_axis(Prober& prober, bool along_x) {
  std::array<int, 256> first_t{}, last_t{}, order{};
  first_t.fill(kSweepMax + 1);
  last_t.fill(kSweepMin - 1);
  for (int polarity : {-1, +1}) {
    for (int t = kSweepMin; t <= kSweepMax; ++t) {
      const std::array<bool, 256> bits = prober.bits([&](int dx, int dy) {
        const int c = along_x ? dx : dy;
        return polarity < 0 ? c >= t : c < t;
      });
      for (int k = 0; k < 256; ++k) {
        if (!bits[k]) continue;
        order[k] = polarity;
        first_t[k] = std::min(first_t[k], t);
        last_t[k] = std::max(last_t[k], t);
      }
    }
  }
  std::array<AxisReading, 256> out;
  for (int k = 0; k < 256; ++k) {
    if (order[k] == 0) continue;
    out[k] = {first_t[k] + 2, last_t[k] - 3, order[k]};
  }
  return out;
}

// A test whose two points share a coordinate c on one axis: a step on that axis times a step
// on the other axis that makes the test read 1 whenever the first step lights both points;
// the last lit step position is c + 3.
int read_shared_coordinate(Prober& prober, int k, bool shared_x, const AxisReading& other) {
  // On the other axis the second point must be the brighter one: it is the larger coordinate
  // when the first is smaller (order -1), else the smaller.
  const int edge = other.order < 0 ? other.high : other.low + 1;
  int last = kSweepMin - 1;
  for (int t = kSweepMin; t <= kSweepMax; ++t) {
    const std::array<bool, 256> bits = prober.bits([&](int dx, int dy) {
      const int c = shared_x ? dx : dy;
      const int o = shared_x ? dy : dx;
      const bool other_lit = other.order < 0 ? o >= edge : o < edge;
      return c >= t && other_lit;
    });
    if (bits[k]) last = t;
  }
  if (last < kSweepMin) throw std::runtime_error("orb_pattern: a test did not respond to probing");
  return last - 3;
}

OrbPattern probe_pattern() {
  Prober prober;
  const std::array<AxisReading, 256> xs = read_axis(prober, true);
  const std::array<AxisReading, 256> ys = read_axis(prober, false);
  OrbPattern pattern;
  for (int k = 0; k < 256; ++k) {
    if (xs[k].order == 0 && ys[k].order == 0)
      throw std::runtime_error("orb_pattern: a test compares a point with itself");
    int x1, x2, y1, y2;
    if (xs[k].order != 0) {
      x1 = xs[k].order < 0 ? xs[k].low : xs[k].high;
      x2 = xs[k].order < 0 ? xs[k].high : xs[k].low;
    } else {
      x1 = x2 = read_shared_coordinate(prober, k, true, ys[k]);
    }
    if (ys[k].order != 0) {
      y1 = ys[k].order < 0 ? ys[k].low : ys[k].high;
      y2 = ys[k].order < 0 ? ys[k].high : ys[k].low;
    } else {
      y1 = y2 = read_shared_coordinate(prober, k, false, xs[k]);
    }
    pattern[k] = {static_cast<int8_t>(x1), static_cast<int8_t>(y1), static_cast<int8_t>(x2),
                  static_cast<int8_t>(y2)};
  }
  return pattern;
}

// The probed pattern must give OpenCV's descriptors exactly on a random image (angle 0, where
// no rounding of a rotated offset is involved).
void check_pattern(const OrbPattern& pattern) {
  cv::Mat image(kProbeSize, kProbeSize, CV_8UC1);
  std::mt19937 random(7);
  for (int y = 0; y < kProbeSize; ++y)
    for (int x = 0; x < kProbeSize; ++x) image.at<uint8_t>(y, x) = random() & 0xff;
  std::vector<cv::KeyPoint> keypoints;
  for (int y = kProbeCentre - 6; y <= kProbeCentre + 6; y += 3)
    for (int x = kProbeCentre - 6; x <= kProbeCentre + 6; x += 3)
      keypoints.emplace_back(static_cast<float>(x), static_cast<float>(y), 31.0f, 0.0f, 1.0f, 0);
  const size_t count = keypoints.size();
  cv::Mat expected;
  cv::ORB::create(10, 1.2f, 1)->compute(image, keypoints, expected);
  // Smoothed exactly as OpenCV's ORB does (a region of a larger bordered image: OpenCV's
  // Gaussian rounds a region's pixels differently from a whole image's by one level now and
  // then, which flips tests whose two values are that close).
  cv::Mat bordered;
  cv::copyMakeBorder(image, bordered, 8, 8, 8, 8, cv::BORDER_REFLECT_101);
  cv::Mat smoothed = bordered(cv::Rect(8, 8, kProbeSize, kProbeSize));
  cv::GaussianBlur(smoothed, smoothed, cv::Size(7, 7), 2.0, 2.0, cv::BORDER_REFLECT_101);
  if (keypoints.size() != count) throw std::runtime_error("orb_pattern: check keypoints lost");
  for (size_t i = 0; i < count; ++i) {
    uint8_t ours[32];
    describe_orb(smoothed, keypoints[i].pt.x, keypoints[i].pt.y, 0.0f, pattern, ours);
    for (int b = 0; b < 32; ++b)
      if (ours[b] != expected.at<uint8_t>(static_cast<int>(i), b))
        throw std::runtime_error("orb_pattern: the probed pattern does not reproduce OpenCV's ORB");
  }
}

}  // namespace

const OrbPattern& orb_pattern() {
  static const OrbPattern pattern = [] {
    const OrbPattern probed = probe_pattern();
    check_pattern(probed);
    return probed;
  }();
  return pattern;
}

}  // namespace cubemap_slam
