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

/// The camera's project_unchecked(): no field-of-view or image check.
Eigen::Vector2d project_unchecked(const CameraModel& camera, const Eigen::Vector3d& ray);

/// The same camera with another field of view: `half_angle` radians off the axis.
CameraModel with_field_of_view(CameraModel camera, double half_angle);

/// The half angle (radians) of the cone of rays the camera projects: its max_angle, narrowed
/// to the model's own bound where that is tighter.
double field_of_view_half_angle(const CameraModel& camera);

}  // namespace cubemap
