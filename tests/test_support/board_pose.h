#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "cubemap/ocam_model.h"

namespace cubemap_test {

/// A detected checkerboard corner: its pixel (u = column, v = row, 0-based) and its point on
/// the board (metres or millimetres, z = 0).
struct BoardCorner {
  Eigen::Vector2d pixel;
  Eigen::Vector3d board_point;
};

/// Corners of the real Ladybug images (../shared/data/real/ladybug/corners.csv), by image
/// index 1..9, converted to 0-based pixels.
std::vector<std::vector<BoardCorner>> read_ladybug_corners(const std::string& path);

/// Pose of the board in the camera (cam_from_board) and its reprojection RMS in pixels.
struct BoardPose {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  double rms_px = 0.0;
  Eigen::Vector3d to_camera(const Eigen::Vector3d& p) const { return rotation * p + translation; }
};

/// Fits the board pose through the camera model: a linear homography on bearings for the
/// start, then Ceres on the pixel reprojection error (autodiff through OcamModel::project).
BoardPose fit_board_pose(const cubemap::OcamModel& camera, const std::vector<BoardCorner>& corners);

}  // namespace cubemap_test
