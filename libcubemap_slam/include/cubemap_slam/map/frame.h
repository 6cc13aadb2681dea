#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/features/deferred_features.h"
#include "cubemap_slam/features/orb_extractor.h"
#include "cubemap_slam/map/map.h"

namespace cubemap_slam {

/// A frame as tracking handles it: its features (shared with the keyframe it may become),
/// its pose once tracked, and per keypoint the map point it was matched to. Owned by the
/// tracker; not part of the Map until it becomes a keyframe.
struct Frame {
  uint64_t index = 0;
  double timestamp = 0.0;
  std::shared_ptr<const FrameFeatures> features;
  /// The partner cameras' features at the same instant (camera k at k - 1), measured on the
  /// same faces, described when first asked for (a new map starts from a stereo frame, a
  /// keyframe gets its partners); empty without partners, null where a partner's frame is
  /// missing.
  std::vector<std::shared_ptr<const DeferredFeatures>> partner_features;
  std::optional<cubemap::Rigid3d> cam_from_world;  ///< empty until tracked
  std::vector<MapPointId> points;                  ///< per keypoint; kNoMapPoint where none
  /// Per partner camera (k at k - 1), per keypoint of its features, the map point matched
  /// by tracking (kNoMapPoint where none); empty where the partner was not searched.
  std::vector<std::vector<MapPointId>> partner_points;

  Frame() = default;
  Frame(uint64_t frame_index, double time, std::shared_ptr<const FrameFeatures> f)
      : index(frame_index),
        timestamp(time),
        features(std::move(f)),
        points(features ? features->size() : 0, kNoMapPoint) {}

  /// Keypoints matched to a map point.
  size_t num_matched() const {
    size_t n = 0;
    for (MapPointId p : points) n += p != kNoMapPoint;
    return n;
  }
  /// The features of camera 0 and its first `partners` partners (index k: partner k), the
  /// partners' described now; null where a partner's frame is missing.
  std::vector<std::shared_ptr<const FrameFeatures>> camera_features(size_t partners) const {
    std::vector<std::shared_ptr<const FrameFeatures>> cameras(partners + 1);
    cameras[0] = features;
    for (size_t k = 0; k < partners && k < partner_features.size(); ++k)
      if (partner_features[k]) cameras[k + 1] = partner_features[k]->get();
    return cameras;
  }
  /// The map points every camera matched: camera 0's, then each partner's (duplicates kept).
  std::vector<MapPointId> matched_points() const {
    std::vector<MapPointId> matched = linked_points(points);
    for (const std::vector<MapPointId>& partner : partner_points) {
      const std::vector<MapPointId> linked = linked_points(partner);
      matched.insert(matched.end(), linked.begin(), linked.end());
    }
    return matched;
  }
};

}  // namespace cubemap_slam
