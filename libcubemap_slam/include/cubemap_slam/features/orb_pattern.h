#pragma once

#include <array>
#include <cstdint>

namespace cubemap_slam {

/// One test of ORB's rotated BRIEF (Rublee et al., "ORB: an efficient alternative to SIFT or
/// SURF", ICCV 2011): two offsets from the keypoint, in its level's pixels before rotation by the
/// keypoint's angle. The descriptor bit is set when the smoothed intensity at (x1, y1) is below
/// the one at (x2, y2).
struct OrbTestPair {
  int8_t x1 = 0, y1 = 0, x2 = 0, y2 = 0;
};

/// The 256 tests in descriptor order: test k is bit k % 8 of byte k / 8.
using OrbPattern = std::array<OrbTestPair, 256>;

/// The pattern of the ORB that OpenCV implements, so that our descriptors are OpenCV's (the
/// vocabularies are trained on them). It is read off `cv::ORB::compute` once per process by
/// probing it with step images (each test's bit flips where a step edge passes one of its two
/// points), then checked bit for bit against OpenCV on a random image. Throws
/// std::runtime_error when the probe or the check fails (an OpenCV whose ORB differs).
const OrbPattern& orb_pattern();

}  // namespace cubemap_slam
