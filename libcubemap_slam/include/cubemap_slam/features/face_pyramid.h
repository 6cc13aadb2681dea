#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

namespace cubemap_slam {

/// Where one level of a face's image pyramid is computed and where keypoints may lie on it.
/// Level coordinates: level pixel X covers the face image's (X + 0.5) scale - 0.5 (the
/// convention of an area-consistent resize); a level image covers a window of them starting
/// at `origin` (real-valued: each level is resized from a window of the one before).
struct PyramidLevelLayout {
  double scale = 1.0;  ///< face-image pixels per level pixel
  cv::Rect source;     ///< window of the previous level's image (level 0: of the face image)
  cv::Rect resized;    ///< where that window lands, resized, in this level's image; the rest
                       ///< of the image is its reflection (past the scaled face, as OpenCV pads)
  cv::Size size;       ///< this level's image size
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  ///< level coordinates of image pixel (0, 0)
  cv::Mat keypoint_mask;        ///< 255 where a keypoint may lie (image pixels)
  cv::Rect keypoint_area;       ///< bounding box of the mask's 255s (image pixels)
  std::vector<cv::Rect> cells;  ///< detection cells holding mask pixels (image pixels)

  /// Face-image pixel of a pixel of this level's image.
  Eigen::Vector2d to_face_image(double x, double y) const {
    return {(x + origin.x() + 0.5) * scale - 0.5, (y + origin.y() + 0.5) * scale - 0.5};
  }
};

/// The pyramid of one face, fixed per camera: levels computed only over the window that the
/// keypoints of that level and their descriptor patches need.
struct FacePyramidLayout {
  double scale_factor = 1.2;  ///< scale between consecutive levels
  std::vector<PyramidLevelLayout> levels;
};

/// Which face-image pixels a keypoint of a level may take: inside `own_region` (the face
/// without its margin) and at least `patch_radius` x scale (face pixels) from any pixel
/// outside the lens' view; `distance_to_invalid` is the face image's distance transform of its
/// validity mask. Cells of `cell_size` level pixels; each level's image keeps `reach` pixels
/// around every keypoint (descriptor and orientation patches).
FacePyramidLayout face_pyramid_layout(const cv::Mat& distance_to_invalid,
                                      const cv::Rect& own_region, int num_levels,
                                      double scale_factor, double patch_radius, int cell_size,
                                      int reach);

/// Computes the level images of `face_image` (level 0 is a window of it, not a copy).
void build_face_pyramid(const cv::Mat& face_image, const FacePyramidLayout& layout,
                        std::vector<cv::Mat>& levels);

}  // namespace cubemap_slam
