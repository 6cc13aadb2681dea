#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "cubemap/camera_models/camera_model.h"

namespace cubemap {

struct LensFieldOfViewOptions {
  int dark_level = 16;  ///< a pixel whose brightest value over the frames is at most this is dark
  double bin_degrees = 0.25;   ///< rings of rays by angle off the axis
  double min_lit_share = 0.5;  ///< a ring is inside the lens while this share of its pixels is lit
  double dark_run_degrees = 2.0;    ///< the edge: the first ring that starts this many dark degrees
  double min_angle_degrees = 20.0;  ///< no edge is sought closer to the axis than this
  /// The edge ring must be in the image over this share of the way around the axis.
  double min_ring_coverage = 0.25;
  void validate() const;
};

/// The lens' field of view read off its frames: outside the image circle a fisheye's pixels
/// stay dark. Pixels are grouped in rings by the angle of their ray off the optical axis
/// (through `camera`'s model, any of them, over all the image: the cone the image corners
/// reach, where fov_from_image_extent says the file gave no field of view). The edge is the
/// first ring, going outward, whose lit share (pixels brighter than the dark level in any of
/// `frames`) falls below the threshold and stays below for the next degrees, where that ring
/// is in the image a quarter of the way around the axis or more, or, for a lens circle the
/// image cuts at its corners (TUM-VI's), in all four quadrants around the axis and dark in
/// every part of it seen (else dark scene in the image corners could pass for it). Returns
/// the full field of view in degrees, or nothing when no edge is in the image (the image lies
/// inside the lens circle) or the frames are dark around the axis. Frames: 8-bit gray of the
/// camera's size (others are ignored).
std::optional<double> detect_lens_field_of_view(const CameraModel& camera,
                                                const std::vector<cv::Mat>& frames,
                                                const LensFieldOfViewOptions& options = {});

/// (The camera with the field of view found: with_fov_degrees in camera_model.h.)

}  // namespace cubemap
