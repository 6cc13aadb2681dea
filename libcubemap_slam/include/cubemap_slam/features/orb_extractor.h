#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "cubemap/bearing_correspondence.h"
#include "cubemap_slam/features/face_pyramid.h"
#include "cubemap_slam/features/orb_descriptor.h"
#include "cubemap_slam/features/quadtree_spread.h"
#include "cubemap_slam/rig.h"

namespace cubemap_slam {

struct OrbOptions {
  int num_features = 2000;  ///< per frame, shared across faces by valid area
  double scale_factor = 1.2;
  int num_levels = 8;
  int initial_fast_threshold = 20;
  int min_fast_threshold = 7;  ///< used where the initial one finds too few corners
  int cell_size_px = 32;       ///< cells of the per-cell FAST threshold, level pixels
  void validate() const;
};

/// A keypoint on a face: the face, its pixel in the face's own region (level-0 pixels), the
/// pyramid level, ORB's orientation (degrees) and response, and its bearing.
struct FaceKeypoint {
  int face = 0;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  int level = 0;
  float angle = 0.0f;
  float response = 0.0f;
  Eigen::Vector3d bearing = Eigen::Vector3d::UnitZ();

  /// The keypoint as libcubemap's geometry takes a measurement (bearing, face, level).
  cubemap::BearingMeasurement measurement() const { return {bearing, face, level}; }
};

/// The features of one frame: keypoints, their ORB descriptors (row i, 32 bytes), and a grid
/// per face for radius searches (16-pixel cells, at most 64 x 64 cells per face: its memory
/// does not grow with the face size).
class FrameFeatures {
 public:
  FrameFeatures() = default;
  FrameFeatures(std::vector<FaceKeypoint> keypoints, cv::Mat descriptors, int num_faces,
                int face_size);

  const std::vector<FaceKeypoint>& keypoints() const { return keypoints_; }
  const cv::Mat& descriptors() const { return descriptors_; }
  const uint8_t* descriptor(size_t i) const {
    return descriptors_.ptr<uint8_t>(static_cast<int>(i));
  }
  size_t size() const { return keypoints_.size(); }

  /// Keypoints of `face` within `radius` pixels of `pixel` (that face's own coordinates;
  /// the pixel may lie outside the face), levels in [min_level, max_level].
  std::vector<size_t> in_radius(int face, const Eigen::Vector2d& pixel, double radius,
                                int min_level = 0, int max_level = 1000) const;

 private:
  static constexpr int kMinGridCell = 16;
  static constexpr int kMaxGridCells = 64;
  std::vector<FaceKeypoint> keypoints_;
  cv::Mat descriptors_;
  int face_size_ = 0;
  int num_faces_ = 0;
  int cells_ = 0;    ///< cells per face side
  int cell_px_ = 1;  ///< a cell's side in pixels
  /// The keypoints of cell c (face-major, then row-major) are cell_items_[cell_begin_[c] ..
  /// cell_begin_[c + 1]).
  std::vector<uint32_t> cell_begin_;
  std::vector<uint32_t> cell_items_;
};

/// ORB on rig faces (Rublee et al. 2011, with ORB-SLAM's spreading; OpenCV's descriptor, so
/// vocabularies trained on OpenCV's ORB stay valid). Per face, a pyramid computed only over the
/// window each level's keypoints need; FAST once per level on the keypoint-valid area (inside
/// the face's own region, on pixels whose patch at that level lies on valid pixels) with
/// ORB-SLAM's per-cell thresholds; a quadtree spread per level; intensity-centroid orientation;
/// rotated BRIEF on the level smoothed once. The frame's budget is shared by valid area over
/// the faces and geometrically over the levels; faces run in parallel on OpenCV's threads.
class OrbExtractor {
 public:
  /// Keeps a reference to `rig`, which must outlive the extractor.
  OrbExtractor(const Rig& rig, const OrbOptions& options = {});
  FrameFeatures extract(const RigImages& images) const;
  const OrbOptions& options() const { return options_; }
  /// The pyramid layout of an active face (fixed per camera).
  const FacePyramidLayout& layout(int face) const { return layouts_[face]; }

 private:
  struct FaceFeatures {
    std::vector<FaceKeypoint> keypoints;
    cv::Mat descriptors;
  };
  FaceFeatures detect_face(int face, const cv::Mat& image, int budget) const;
  std::vector<Corner> detect_corners(const cv::Mat& level_image,
                                     const PyramidLevelLayout& level) const;

  const Rig* rig_;
  OrbOptions options_;
  std::shared_ptr<const RotatedOrbPattern> rotated_pattern_;
  std::vector<FacePyramidLayout> layouts_;  ///< per face (empty for inactive ones)
  std::vector<double> valid_share_;         ///< per face: share of the frame's budget
  std::vector<double> level_share_;         ///< per level: share of a face's budget
  int face_size_ = 0;
};

/// Hamming distance of two 32-byte ORB descriptors.
int hamming_distance(const uint8_t* a, const uint8_t* b);

/// Keypoints of `features` whose bearing lies within `radius_px` (face pixels, each face's
/// own frame) of `bearing`, on every active face the window reaches: near a seam the search
/// continues in the neighbouring face by bearing, never in cross-layout pixels.
std::vector<size_t> search_by_bearing(const Rig& rig, const FrameFeatures& features,
                                      const Eigen::Vector3d& bearing, double radius_px,
                                      int min_level = 0, int max_level = 1000);

/// Keeps the matches whose orientation change falls in the three most common of 30 bins
/// (ORB-SLAM's rotation consistency check). `angle_change[i]` in degrees.
std::vector<char> rotation_consistent(const std::vector<float>& angle_change);

}  // namespace cubemap_slam
