#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "cubemap_slam/features/orb_pattern.h"

namespace cubemap_slam {

/// Bytes of an ORB descriptor (256 bits).
constexpr int kOrbDescriptorBytes = 32;

/// Pixels around a keypoint that orientation and description read (level pixels): the
/// orientation disc, and the rotated tests plus the smoothing kernel's reach.
constexpr int kOrientationRadius = 15;
constexpr int kDescriptorReach = 22;

/// ORB's smoothing before the binary tests: a 7 x 7 Gaussian, sigma 2, borders reflected.
void smooth_for_descriptors(const cv::Mat& image, cv::Mat& smoothed);

/// ORB's orientation (Rublee et al. 2011, intensity centroid): the direction, in degrees in
/// [0, 360), from the pixel (x, y) to the intensity centroid of the disc of radius 15 around
/// it, with x right and y down. The disc must lie inside `image` (8-bit gray).
float intensity_centroid_angle(const cv::Mat& image, int x, int y);

/// The 32-byte rotated BRIEF descriptor of the keypoint at pixel (x, y) of `smoothed` with
/// orientation `angle_degrees`: each test's offsets rotated by the angle and rounded to a pixel,
/// as OpenCV's ORB does. Pixels within kDescriptorReach - 3 of (x, y) must lie in the image.
void describe_orb(const cv::Mat& smoothed, float x, float y, float angle_degrees,
                  const OrbPattern& pattern, uint8_t out[32]);

/// ORB's tests turned to each of `kBins` orientations once (rounded offsets, as describe_orb
/// rounds them), so that describing a keypoint is table reads: its angle is taken to the
/// nearest bin (0.7 degrees apart, offsets move by at most 0.1 px).
class RotatedOrbPattern {
 public:
  static constexpr int kBins = 512;
  explicit RotatedOrbPattern(const OrbPattern& pattern);
  /// describe_orb with the angle taken to the nearest bin; (x, y) an integer pixel.
  void describe(const cv::Mat& smoothed, int x, int y, float angle_degrees, uint8_t out[32]) const;

 private:
  struct Offset {
    int8_t dx, dy;
  };
  std::vector<Offset> offsets_;  ///< [bin][512 points: test k's first then second]
};

}  // namespace cubemap_slam
