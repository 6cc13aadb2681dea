#pragma once

#include <string_view>

#include "cubemap/camera_models/camera_model.h"

namespace cubemap {

/// The models a camera can be converted to.
enum class FitTarget { kOcam, kKannalaBrandt, kDoubleSphere, kExtendedUnified, kUnified };

/// "ocam", "kb", "ds", "eucm", "ucm" (unified / Mei, no distortion); false for another name.
bool parse_fit_target(std::string_view name, FitTarget* target);

/// How well a fitted camera reproduces the source, on the rays it was fitted to.
struct FitReport {
  double rms_px = 0.0;            ///< pixel distance, root mean square
  double max_px = 0.0;            ///< ... and the largest
  double holds_up_to_deg = 0.0;   ///< every ray up to this angle off the axis within 0.1 px
  double fitted_up_to_deg = 0.0;  ///< the widest ray fitted (the source's field of view)
  size_t rays = 0;
  /// The fitted camera's frame is the source's turned by this about the optical axis (x
  /// toward y): OCamCalib's affine matrix turns the image, which the other models cannot.
  double roll_deg = 0.0;
};

/// The same camera in another model: rays over the source's field of view (up to where it
/// leaves the image), every 0.5 degree off the axis and 5 degrees around it, projected
/// through the source; the target's parameters are fitted to those pixels (Ceres, numeric
/// derivatives; for OCamCalib, its unprojection polynomial by linear least squares, the
/// inverse polynomial fitted by OcamModel). The target keeps the source's image size and
/// field of view; from OCamCalib to another model, a roll about the axis is fitted too (see
/// FitReport::roll_deg). Throws std::invalid_argument when the source projects too few rays.
CameraModel fit_camera_model(const CameraModel& source, FitTarget target, FitReport* report);

}  // namespace cubemap
