#pragma once

#include <string_view>
#include <variant>

#include "cubemap/camera_models/double_sphere.h"
#include "cubemap/camera_models/extended_unified.h"
#include "cubemap/camera_models/kannala_brandt.h"
#include "cubemap/camera_models/pinhole_radtan.h"
#include "cubemap/camera_models/unified.h"
#include "cubemap/ocam_model.h"

namespace cubemap {

/// One central camera in any of the models libcubemap knows.
using CameraModel = std::variant<OcamModel, KannalaBrandtModel, DoubleSphereModel,
                                 ExtendedUnifiedModel, UnifiedModel, PinholeRadtanModel>;

/// "ocam", "kb4", "ds", "eucm", "ucm" or "pinhole-radtan".
std::string_view model_name(const CameraModel& camera);

/// Image size of the camera, (width, height).
Eigen::Vector2i image_size(const CameraModel& camera);

/// The camera's project(): false outside its field of view or image.
bool project(const CameraModel& camera, const Eigen::Vector3d& ray, Eigen::Vector2d* pixel);

/// The unit bearing of a pixel; false where the model gives the pixel no ray (outside its
/// image circle or beyond its field of view, as the model defines it).
bool unproject(const CameraModel& camera, const Eigen::Vector2d& pixel, Eigen::Vector3d* ray);

/// True when the ray (any length) lies inside the camera's field-of-view cone
/// (field_of_view_half_angle around +z).
bool in_field_of_view(const CameraModel& camera, const Eigen::Vector3d& ray);

/// True when the pixel has a ray inside the field of view and lies in the image: the camera's
/// valid image region.
bool is_valid_pixel(const CameraModel& camera, const Eigen::Vector2d& pixel);

/// The same camera for images resized by `scale` to new_width x new_height (pixel centres
/// mapped as cv::resize maps them: (p + 0.5) * scale - 0.5).
CameraModel scaled(const CameraModel& camera, double scale, int new_width, int new_height);

/// The camera's project_unchecked(): no field-of-view or image check.
Eigen::Vector2d project_unchecked(const CameraModel& camera, const Eigen::Vector3d& ray);

/// The same camera with another field of view: `half_angle` radians off the axis.
CameraModel with_field_of_view(CameraModel camera, double half_angle);

/// The half angle (radians) of the cone of rays the camera projects: its max_angle, narrowed
/// to the model's own bound where that is tighter.
double field_of_view_half_angle(const CameraModel& camera);

/// The same camera with a full field of view of `fov_degrees` (with_field_of_view of half of
/// it, in radians). Throws std::invalid_argument outside (0, 360] degrees, and where the
/// model refuses it (OCamCalib: beyond the polynomial's calibrated range).
CameraModel with_fov_degrees(const CameraModel& camera, double fov_degrees);

/// Whether the camera's cone is where its image corners reach rather than the lens' field of
/// view (its file gave none: OCamCalib, Kalibr, basalt, ORB-SLAM3, OpenCV and stella_vslam
/// files carry no field of view): detect_lens_field_of_view reads the lens' off its frames.
bool fov_from_image_extent(const CameraModel& camera);

/// The full field of view in degrees: twice field_of_view_half_angle.
double fov_degrees(const CameraModel& camera);

}  // namespace cubemap
