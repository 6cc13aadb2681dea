#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "cubemap/camera_models/camera_model.h"
#include "cubemap/cube_face.h"
#include "cubemap/pixel_warp.h"
#include "cubemap/virtual_pinhole.h"

namespace cubemap {

/// Fisheye position (CV_32FC2, NaN where the view's ray is outside the camera's field of
/// view or image) of every pixel of a virtual pinhole view. Computed in parallel. `method`
/// applies to OCamCalib cameras; the other models have one projection.
cv::Mat compute_source_positions(const CameraModel& camera, const VirtualPinhole& view,
                                 ProjectionMethod method = ProjectionMethod::kInversePolynomial);

/// The camera's valid image region as a CV_8UC1 mask (255: in the image and inside the
/// field of view), e.g. for detectors that run on the fisheye image itself.
cv::Mat fisheye_valid_mask(const CameraModel& camera);

/// The faces of one fisheye frame. faces[index_of(face)] is the (W + 2m)^2 image of a face
/// the remapper renders, empty for the others; the rendered faces are views into one
/// buffer, `stacked`, one below the other in the order of CubemapRemapper::faces().
struct CubemapImages {
  cv::Mat stacked;
  std::array<cv::Mat, kNumCubeFaces> faces;
};

/// Remaps fisheye frames onto cube faces. Built once per (camera, face size, margin): the
/// lookup tables are computed in the constructor, then remap() only samples.
class CubemapRemapper {
 public:
  /// Renders the faces the camera's field of view needs (faces_for_field_of_view).
  CubemapRemapper(const CameraModel& camera, int face_size, int margin = 0);
  CubemapRemapper(const CameraModel& camera, const CubeGeometry& geometry,
                  std::vector<CubeFace> faces);

  const CubeGeometry& geometry() const { return geometry_; }
  const std::vector<CubeFace>& faces() const { return faces_; }
  bool renders(CubeFace face) const { return slot_[index_of(face)] >= 0; }
  cv::Size camera_size() const { return camera_size_; }

  /// Samples every rendered face of `fisheye` (CV_8UC1 or CV_8UC3, the camera's size) with
  /// bilinear interpolation; `out` keeps its buffer across calls. Throws
  /// std::invalid_argument for a wrong size or type.
  void remap(const cv::Mat& fisheye, CubemapImages& out) const;

  /// Validity mask of a rendered face's (W + 2m)^2 image (255: the ray is seen by the
  /// camera); a view into the remapper's own mask, empty for faces not rendered.
  cv::Mat mask(CubeFace face) const;
  /// Fisheye position that face pixel (x, y) of the (W + 2m)^2 image samples; empty where
  /// the pixel is masked.
  std::optional<Eigen::Vector2d> sampled_position(CubeFace face, int x, int y) const;
  /// The lookup of all rendered faces, stacked as in CubemapImages::stacked.
  const PixelWarp& warp() const { return warp_; }

  /// The unfolded cross (4W x 3W): top above front; left, front, right, back in a row; bottom
  /// below. Faces appear without their margins; faces not rendered are black.
  void compose_cross(const CubemapImages& faces, cv::Mat& cross) const;
  /// remap() then compose_cross().
  void remap_cross(const cv::Mat& fisheye, cv::Mat& cross) const;
  /// The validity mask in the cross layout.
  cv::Mat cross_mask() const;

  /// Top-left corner of a face's W x W square in the cross image.
  static cv::Point cross_origin(CubeFace face, int face_size);

 private:
  CubeGeometry geometry_;
  std::vector<CubeFace> faces_;
  cv::Size camera_size_;
  std::array<int, kNumCubeFaces> slot_;  ///< position in the stack, -1: not rendered
  PixelWarp warp_;
};

/// A single virtual pinhole rectification of the fisheye (the paper's ORB-Rect baseline:
/// VirtualPinhole::centered(100, W/2)), from the same machinery as the cube faces.
class PinholeRectifier {
 public:
  PinholeRectifier(const CameraModel& camera, const VirtualPinhole& view);

  const VirtualPinhole& view() const { return view_; }
  void rectify(const cv::Mat& fisheye, cv::Mat& out) const { warp_.apply(fisheye, out); }
  const cv::Mat& mask() const { return warp_.mask(); }
  const PixelWarp& warp() const { return warp_; }

 private:
  VirtualPinhole view_;
  PixelWarp warp_;
};

}  // namespace cubemap
