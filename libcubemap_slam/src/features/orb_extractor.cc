#include "cubemap_slam/features/orb_extractor.h"

#include "cubemap_slam/features/orb_descriptor.h"
#include "cubemap_slam/features/quadtree_spread.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <opencv2/core/utility.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace cubemap_slam {
namespace {

constexpr double kPatchRadius = 16.0;  // ORB's 31 x 31 patch, at level 0

}  // namespace

void OrbOptions::validate() const {
  if (num_features < 10 || scale_factor <= 1.0 || num_levels < 1 || initial_fast_threshold < 1 ||
      min_fast_threshold < 1 || min_fast_threshold > initial_fast_threshold || cell_size_px < 4) {
    throw std::invalid_argument("OrbOptions: a value is out of range");
  }
}

FrameFeatures::FrameFeatures(std::vector<FaceKeypoint> keypoints, cv::Mat descriptors,
                             int num_faces, int face_size)
    : keypoints_(std::move(keypoints)),
      descriptors_(std::move(descriptors)),
      face_size_(face_size),
      num_faces_(std::max(num_faces, 0)) {
  cells_ = std::clamp((face_size + kMinGridCell - 1) / kMinGridCell, 1, kMaxGridCells);
  cell_px_ = std::max(1, (face_size + cells_ - 1) / cells_);
  const size_t per_face = static_cast<size_t>(cells_) * cells_;
  std::vector<uint32_t> cell_of(keypoints_.size());
  cell_begin_.assign(num_faces_ * per_face + 1, 0);
  for (size_t i = 0; i < keypoints_.size(); ++i) {
    const FaceKeypoint& k = keypoints_[i];
    if (k.face < 0 || k.face >= num_faces_) {
      cell_of[i] = UINT32_MAX;
      continue;
    }
    const int cx = std::clamp(static_cast<int>(k.pixel.x() / cell_px_), 0, cells_ - 1);
    const int cy = std::clamp(static_cast<int>(k.pixel.y() / cell_px_), 0, cells_ - 1);
    cell_of[i] = static_cast<uint32_t>(k.face * per_face + cy * cells_ + cx);
    ++cell_begin_[cell_of[i] + 1];
  }
  for (size_t c = 1; c < cell_begin_.size(); ++c) cell_begin_[c] += cell_begin_[c - 1];
  cell_items_.resize(cell_begin_.back());
  std::vector<uint32_t> next(cell_begin_.begin(), cell_begin_.end() - 1);
  for (size_t i = 0; i < keypoints_.size(); ++i)
    if (cell_of[i] != UINT32_MAX) cell_items_[next[cell_of[i]]++] = static_cast<uint32_t>(i);
}

std::vector<size_t> FrameFeatures::in_radius(int face, const Eigen::Vector2d& pixel, double radius,
                                             int min_level, int max_level) const {
  std::vector<size_t> found;
  if (face < 0 || face >= num_faces_ || cell_begin_.empty()) return found;
  const double cell = cell_px_;
  const double x_low = std::floor((pixel.x() - radius) / cell);
  const double x_high = std::floor((pixel.x() + radius) / cell);
  const double y_low = std::floor((pixel.y() - radius) / cell);
  const double y_high = std::floor((pixel.y() + radius) / cell);
  if (!(x_high >= 0 && y_high >= 0 && x_low < cells_ && y_low < cells_)) return found;
  const double last = cells_ - 1;
  const int x0 = static_cast<int>(std::max(0.0, x_low));
  const int x1 = static_cast<int>(std::min(last, x_high));
  const int y0 = static_cast<int>(std::max(0.0, y_low));
  const int y1 = static_cast<int>(std::min(last, y_high));
  const double r2 = radius * radius;
  const size_t face_cells = static_cast<size_t>(face) * cells_ * cells_;
  for (int cy = y0; cy <= y1; ++cy) {
    for (int cx = x0; cx <= x1; ++cx) {
      const size_t c = face_cells + static_cast<size_t>(cy) * cells_ + cx;
      for (uint32_t n = cell_begin_[c]; n < cell_begin_[c + 1]; ++n) {
        const size_t i = cell_items_[n];
        const FaceKeypoint& k = keypoints_[i];
        if (k.level < min_level || k.level > max_level) continue;
        if ((k.pixel - pixel).squaredNorm() <= r2) found.push_back(i);
      }
    }
  }
  return found;
}

OrbExtractor::OrbExtractor(const Rig& rig, const OrbOptions& options)
    : rig_(&rig),
      options_(options),
      rotated_pattern_(std::make_shared<const RotatedOrbPattern>(orb_pattern())) {
  options_.validate();
  face_size_ = rig.faces().front().width;
  layouts_.resize(rig.faces().size());
  valid_share_.assign(rig.faces().size(), 0.0);
  // The masks are fixed per camera: where each level's keypoints may lie (how far each pixel
  // is from an invalid one bounds the patch there), and each face's share of the budget by
  // valid area.
  double total = 0.0;
  const cv::Rect own(rig.margin(), rig.margin(), face_size_, face_size_);
  for (int f : rig.active_faces()) {
    const cv::Mat mask = rig.mask(f);
    cv::Mat distance;
    cv::distanceTransform(mask, distance, cv::DIST_L2, 3);
    layouts_[f] = face_pyramid_layout(distance, own, options_.num_levels, options_.scale_factor,
                                      kPatchRadius, options_.cell_size_px, kDescriptorReach);
    valid_share_[f] = cv::countNonZero(mask(own));
    total += valid_share_[f];
  }
  for (double& share : valid_share_) share = total > 0 ? share / total : 0.0;
  // ORB-SLAM's split of a budget over the levels: geometric, by the inverse scale factor.
  const double factor = 1.0 / options_.scale_factor;
  const double first = (1.0 - factor) / (1.0 - std::pow(factor, options_.num_levels));
  for (int l = 0; l < options_.num_levels; ++l) level_share_.push_back(first * std::pow(factor, l));
}

std::vector<Corner> OrbExtractor::detect_corners(const cv::Mat& level_image,
                                                 const PyramidLevelLayout& level) const {
  // ORB-SLAM's rule per cell: the FAST corners at the initial threshold, or at the lower one
  // in a cell that has none. FAST runs once at the initial threshold over the keypoints' area
  // (with FAST's 3-pixel ring), then at the lower threshold only on the cells left empty.
  const cv::Rect image_rect(cv::Point(), level_image.size());
  const cv::Rect& area = level.keypoint_area;
  const int cell = options_.cell_size_px;
  const int columns = (area.width + cell - 1) / cell;
  const int rows = (area.height + cell - 1) / cell;
  std::vector<char> strong_cell(static_cast<size_t>(columns) * rows, 0);
  auto cell_of = [&](int x, int y) { return (y - area.y) / cell * columns + (x - area.x) / cell; };
  std::vector<Corner> corners;
  std::vector<cv::KeyPoint> found;
  auto collect = [&](const cv::Rect& where, int threshold, bool mark) {
    const cv::Rect window =
        cv::Rect(where.x - 3, where.y - 3, where.width + 6, where.height + 6) & image_rect;
    cv::FAST(level_image(window), found, threshold, true);
    for (const cv::KeyPoint& k : found) {
      const int x = static_cast<int>(k.pt.x) + window.x;
      const int y = static_cast<int>(k.pt.y) + window.y;
      if (!where.contains(cv::Point(x, y)) || !level.keypoint_mask.at<uint8_t>(y, x)) continue;
      corners.push_back({x, y, k.response});
      if (mark) strong_cell[cell_of(x, y)] = 1;
    }
  };
  collect(area, options_.initial_fast_threshold, true);
  for (const cv::Rect& c : level.cells) {
    if (!strong_cell[cell_of(c.x, c.y)]) collect(c, options_.min_fast_threshold, false);
  }
  return corners;
}

OrbExtractor::FaceFeatures OrbExtractor::detect_face(int face, const cv::Mat& image,
                                                     int budget) const {
  const FacePyramidLayout& layout = layouts_[face];
  std::vector<cv::Mat> levels;
  build_face_pyramid(image, layout, levels);
  FaceFeatures out;
  std::vector<uint8_t> descriptors;
  // Coarse to fine: what a level cannot fill passes to the next finer one.
  double carry = 0.0;
  cv::Mat smoothed;
  for (int l = options_.num_levels - 1; l >= 0; --l) {
    const PyramidLevelLayout& level = layout.levels[l];
    const double wanted = budget * level_share_[l] + carry;
    const int target = static_cast<int>(std::lround(wanted));
    if (levels[l].empty() || target <= 0) {
      carry = wanted;
      continue;
    }
    const std::vector<Corner> corners = detect_corners(levels[l], level);
    const std::vector<int> picked = quadtree_spread(corners, level.keypoint_area, target);
    carry = wanted - static_cast<double>(picked.size());
    if (picked.empty()) continue;
    // Smoothed only where the tests of this level's keypoints read (ORB's reach), with the
    // smoothing's own three pixels on top so that those pixels see no border.
    const cv::Rect window =
        cv::Rect(level.keypoint_area.x - kDescriptorReach, level.keypoint_area.y - kDescriptorReach,
                 level.keypoint_area.width + 2 * kDescriptorReach,
                 level.keypoint_area.height + 2 * kDescriptorReach) &
        cv::Rect(cv::Point(), levels[l].size());
    smooth_for_descriptors(levels[l](window), smoothed);
    for (int i : picked) {
      const Corner& c = corners[i];
      FaceKeypoint k;
      k.face = face;
      const Eigen::Vector2d face_pixel = level.to_face_image(c.x, c.y);
      k.pixel = face_pixel - Eigen::Vector2d(rig_->margin(), rig_->margin());
      k.level = l;
      k.angle = intensity_centroid_angle(levels[l], c.x, c.y);
      k.response = c.response;
      out.keypoints.push_back(k);
      const size_t at = descriptors.size();
      descriptors.resize(at + kOrbDescriptorBytes);
      rotated_pattern_->describe(smoothed, c.x - window.x, c.y - window.y, k.angle,
                                 descriptors.data() + at);
    }
  }
  out.descriptors = cv::Mat(static_cast<int>(out.keypoints.size()), kOrbDescriptorBytes, CV_8UC1);
  if (!descriptors.empty())
    std::memcpy(out.descriptors.data, descriptors.data(), descriptors.size());
  return out;
}

FrameFeatures OrbExtractor::extract(const RigImages& images) const {
  const std::vector<int>& active = rig_->active_faces();
  std::vector<FaceFeatures> per_face(active.size());
  // Faces are independent: spread over OpenCV's threads, gathered in face order.
  cv::parallel_for_(cv::Range(0, static_cast<int>(active.size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      const int f = active[i];
      const int budget = static_cast<int>(std::lround(options_.num_features * valid_share_[f]));
      if (budget > 0) per_face[i] = detect_face(f, images.faces[f], budget);
    }
  });
  std::vector<FaceKeypoint> keypoints;
  std::vector<cv::Mat> descriptor_blocks;
  for (FaceFeatures& found : per_face) {
    if (found.keypoints.empty()) continue;
    for (FaceKeypoint& k : found.keypoints) {
      k.bearing = rig_->faces()[k.face].unproject(k.pixel);
      keypoints.push_back(k);
    }
    descriptor_blocks.push_back(found.descriptors);
  }
  cv::Mat all;
  if (!descriptor_blocks.empty()) cv::vconcat(descriptor_blocks, all);
  return FrameFeatures(std::move(keypoints), all, static_cast<int>(rig_->faces().size()),
                       face_size_);
}

std::vector<size_t> search_by_bearing(const Rig& rig, const FrameFeatures& features,
                                      const Eigen::Vector3d& bearing, double radius_px,
                                      int min_level, int max_level) {
  std::vector<size_t> found;
  for (int f : rig.active_faces()) {
    const cubemap::VirtualPinhole& face = rig.faces()[f];
    Eigen::Vector2d pixel;
    if (!face.project(bearing, &pixel)) continue;
    if (pixel.x() < -radius_px || pixel.y() < -radius_px || pixel.x() > face.width + radius_px ||
        pixel.y() > face.height + radius_px) {
      continue;
    }
    const std::vector<size_t> here = features.in_radius(f, pixel, radius_px, min_level, max_level);
    found.insert(found.end(), here.begin(), here.end());
  }
  return found;
}

std::vector<char> rotation_consistent(const std::vector<float>& angle_change) {
  constexpr int kBins = 30;
  std::vector<std::vector<size_t>> bins(kBins);
  for (size_t i = 0; i < angle_change.size(); ++i) {
    float a = std::fmod(angle_change[i], 360.0f);
    if (a < 0) a += 360.0f;
    bins[std::min(kBins - 1, static_cast<int>(a * kBins / 360.0f))].push_back(i);
  }
  std::vector<int> order(kBins);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return bins[a].size() > bins[b].size(); });
  std::vector<char> keep(angle_change.size(), 0);
  for (int k = 0; k < 3; ++k) {
    // ORB-SLAM keeps the second and third bins only when they hold a tenth of the first.
    if (k > 0 && bins[order[k]].size() < 0.1 * bins[order[0]].size()) break;
    for (size_t i : bins[order[k]]) keep[i] = 1;
  }
  return keep;
}

}  // namespace cubemap_slam
