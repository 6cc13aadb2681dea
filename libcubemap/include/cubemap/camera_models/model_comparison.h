#pragma once

#include <cstddef>

#include "cubemap/camera_models/camera_model.h"

namespace cubemap {

/// How far apart two models of one camera put its pixels.
struct CameraComparison {
  double rms_px = 0.0;  ///< pixel distance, root mean square
  double max_px = 0.0;  ///< ... and the largest
  /// The roll about the optical axis (x toward y) that turns `a`'s rays into `b`'s, degrees:
  /// a conversion from OCamCalib may turn the frame (FitReport::roll_deg).
  double roll_deg = 0.0;
  size_t pixels = 0;       ///< compared
  double up_to_deg = 0.0;  ///< the widest compared ray off the axis
};

/// The two cameras compared on a grid of pixels (every `step_px`) valid in both (inside both
/// fields of view, is_valid_pixel):
/// each pixel's ray through `a`, turned by the roll that best aligns `b`'s rays of the same
/// pixels with them, projected through `b`; the distance to the pixel it came from. Works on
/// the models alone (for two files of one camera), independently of how either was made.
/// Throws std::invalid_argument when the images differ in size or fewer than 10 pixels are
/// valid in both.
CameraComparison compare_cameras(const CameraModel& a, const CameraModel& b, double step_px = 4.0);

}  // namespace cubemap
