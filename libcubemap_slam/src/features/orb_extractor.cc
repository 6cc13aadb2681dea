#include "cubemap_slam/features/orb_extractor.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace cubemap_slam {
namespace {

constexpr int kDescriptorBytes = 32;
constexpr double kPatchRadius = 16.0;  // ORB's 31 x 31 patch, at level 0
constexpr int kEdgeThreshold = 19;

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
      face_size_(face_size) {
  cells_ = (face_size + kGridCell - 1) / kGridCell;
  grid_.assign(num_faces, std::vector<std::vector<size_t>>(cells_ * cells_));
  for (size_t i = 0; i < keypoints_.size(); ++i) {
    const FaceKeypoint& k = keypoints_[i];
    const int cx = std::clamp(static_cast<int>(k.pixel.x() / kGridCell), 0, cells_ - 1);
    const int cy = std::clamp(static_cast<int>(k.pixel.y() / kGridCell), 0, cells_ - 1);
    grid_[k.face][cy * cells_ + cx].push_back(i);
  }
}

std::vector<size_t> FrameFeatures::in_radius(int face, const Eigen::Vector2d& pixel, double radius,
                                             int min_level, int max_level) const {
  std::vector<size_t> found;
  if (face < 0 || face >= static_cast<int>(grid_.size()) || cells_ == 0) return found;
  const int x0 = std::max(0, static_cast<int>(std::floor((pixel.x() - radius) / kGridCell)));
  const int x1 =
      std::min(cells_ - 1, static_cast<int>(std::floor((pixel.x() + radius) / kGridCell)));
  const int y0 = std::max(0, static_cast<int>(std::floor((pixel.y() - radius) / kGridCell)));
  const int y1 =
      std::min(cells_ - 1, static_cast<int>(std::floor((pixel.y() + radius) / kGridCell)));
  const double r2 = radius * radius;
  for (int cy = y0; cy <= y1; ++cy) {
    for (int cx = x0; cx <= x1; ++cx) {
      for (size_t i : grid_[face][cy * cells_ + cx]) {
        const FaceKeypoint& k = keypoints_[i];
        if (k.level < min_level || k.level > max_level) continue;
        if ((k.pixel - pixel).squaredNorm() <= r2) found.push_back(i);
      }
    }
  }
  return found;
}

OrbExtractor::OrbExtractor(const Rig& rig, const OrbOptions& options)
    : rig_(&rig), options_(options) {
  options_.validate();
  face_size_ = rig.faces().front().width;
  distance_to_invalid_.resize(rig.faces().size());
  valid_share_.assign(rig.faces().size(), 0.0);
  // The masks are fixed per camera: how far each pixel is from an invalid one (how large a
  // patch may be there), and each face's share of the budget by valid area.
  double total = 0.0;
  for (int f : rig.active_faces()) {
    const cv::Mat mask = rig.mask(f);
    cv::distanceTransform(mask, distance_to_invalid_[f], cv::DIST_L2, 3);
    valid_share_[f] =
        cv::countNonZero(mask(cv::Rect(rig.margin(), rig.margin(), face_size_, face_size_)));
    total += valid_share_[f];
  }
  for (double& share : valid_share_) share = total > 0 ? share / total : 0.0;
}

double OrbExtractor::level_sigma(int level) const { return std::pow(options_.scale_factor, level); }

OrbExtractor::FaceFeatures OrbExtractor::detect_face(int face, const cv::Mat& image,
                                                     int budget) const {
  const int m = rig_->margin();
  const cv::Mat& distance = distance_to_invalid_[face];
  // Corners only in the face's own region, on pixels whose level-0 patch is valid.
  cv::Mat mask = distance >= kPatchRadius;
  cv::Mat own = cv::Mat::zeros(mask.size(), CV_8UC1);
  own(cv::Rect(m, m, face_size_, face_size_)).setTo(255);
  mask &= own;
  // One ORB pass detects and describes (one pyramid); a second, with the lower FAST
  // threshold, only where the first found too few corners.
  std::vector<cv::KeyPoint> corners;
  cv::Mat descriptors;
  for (int threshold : {options_.initial_fast_threshold, options_.min_fast_threshold}) {
    const cv::Ptr<cv::ORB> orb =
        cv::ORB::create(3 * budget, static_cast<float>(options_.scale_factor), options_.num_levels,
                        kEdgeThreshold, 0, 2, cv::ORB::HARRIS_SCORE, 31, threshold);
    orb->detectAndCompute(image, mask, corners, descriptors);
    if (static_cast<int>(corners.size()) >= budget || threshold == options_.min_fast_threshold)
      break;
  }
  // The patch at the keypoint's level must stay on valid pixels; then an even spread: the
  // best corner of every cell first, then the second best, ...
  std::map<int, std::vector<int>> cells;
  for (int i = 0; i < static_cast<int>(corners.size()); ++i) {
    const cv::KeyPoint& k = corners[i];
    const int x = std::clamp(static_cast<int>(std::lround(k.pt.x)), 0, distance.cols - 1);
    const int y = std::clamp(static_cast<int>(std::lround(k.pt.y)), 0, distance.rows - 1);
    if (distance.at<float>(y, x) < kPatchRadius * level_sigma(k.octave)) continue;
    const int key = static_cast<int>(k.pt.y) / options_.cell_size_px * 10000 +
                    static_cast<int>(k.pt.x) / options_.cell_size_px;
    cells[key].push_back(i);
  }
  for (auto& [key, list] : cells) {
    std::stable_sort(list.begin(), list.end(),
                     [&](int a, int b) { return corners[a].response > corners[b].response; });
  }
  std::vector<int> kept;
  for (size_t rank = 0; static_cast<int>(kept.size()) < budget; ++rank) {
    bool any = false;
    for (auto& [key, list] : cells) {
      if (rank < list.size()) {
        kept.push_back(list[rank]);
        any = true;
        if (static_cast<int>(kept.size()) >= budget) break;
      }
    }
    if (!any) break;
  }
  FaceFeatures out;
  out.descriptors.create(static_cast<int>(kept.size()), kDescriptorBytes, CV_8UC1);
  for (size_t n = 0; n < kept.size(); ++n) {
    out.keypoints.push_back(corners[kept[n]]);
    descriptors.row(kept[n]).copyTo(out.descriptors.row(static_cast<int>(n)));
  }
  return out;
}

FrameFeatures OrbExtractor::extract(const RigImages& images) const {
  std::vector<FaceKeypoint> keypoints;
  std::vector<cv::Mat> descriptor_blocks;
  const int m = rig_->margin();
  // One face at a time: OpenCV's ORB already spreads its pyramid work over the cores.
  for (int f : rig_->active_faces()) {
    const int budget = static_cast<int>(std::lround(options_.num_features * valid_share_[f]));
    if (budget <= 0) continue;
    const FaceFeatures found = detect_face(f, images.faces[f], budget);
    if (found.keypoints.empty()) continue;
    for (const cv::KeyPoint& k : found.keypoints) {
      FaceKeypoint fk;
      fk.face = f;
      fk.pixel = Eigen::Vector2d(k.pt.x - m, k.pt.y - m);
      fk.level = k.octave;
      fk.angle = k.angle;
      fk.response = k.response;
      fk.bearing = rig_->faces()[f].unproject(fk.pixel);
      keypoints.push_back(fk);
    }
    descriptor_blocks.push_back(found.descriptors);
  }
  cv::Mat all;
  if (!descriptor_blocks.empty()) cv::vconcat(descriptor_blocks, all);
  return FrameFeatures(std::move(keypoints), all, static_cast<int>(rig_->faces().size()),
                       face_size_);
}

namespace {

// Bits set in a 64-bit word without the popcnt instruction (the build targets plain x86-64,
// where __builtin_popcountll becomes a libgcc call): the classic SWAR reduction.
inline int bit_count(uint64_t x) {
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0full;
  return static_cast<int>((x * 0x0101010101010101ull) >> 56);
}

}  // namespace

int hamming_distance(const uint8_t* a, const uint8_t* b) {
  int distance = 0;
  for (int i = 0; i < kDescriptorBytes; i += 8) {
    uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    distance += bit_count(x ^ y);
  }
  return distance;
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
