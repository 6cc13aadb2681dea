#pragma once
// The elements a Map holds (keyframes, map points) and the values it hands out about them.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/features/orb_extractor.h"

namespace cubemap_slam {

using KeyFrameId = uint64_t;
using MapPointId = uint64_t;
/// One map of the atlas: keyframes of different maps share no point and no covisibility, and
/// each map has its own world frame and scale.
using MapId = uint32_t;
inline constexpr MapPointId kNoMapPoint = std::numeric_limits<MapPointId>::max();
inline constexpr KeyFrameId kNoKeyframe = std::numeric_limits<KeyFrameId>::max();

/// A keyframe: its pose, its (immutable) features, and per keypoint the map point it
/// observes. Covisibility weights count shared map points; the spanning tree links each
/// keyframe to the one it shares most with when it was connected.
struct KeyFrame {
  KeyFrameId id = 0;
  MapId map = 0;  ///< the atlas map it belongs to (its world frame)
  /// The rig's camera that took it: 0, the tracked one; k > 0, its k-th partner camera at
  /// the same instant (SystemOptions::partners). The trajectories hold camera 0's.
  uint32_t camera = 0;
  /// A partner's (camera != 0): the camera-0 keyframe of the same instant it is attached to,
  /// at cam_from_base (x_this = cam_from_base * x_base): its pose follows the base's, and it
  /// goes when the base goes. On a camera-0 keyframe: its partners, by camera.
  std::optional<KeyFrameId> rig_base;
  std::vector<KeyFrameId> rig_partners;
  cubemap::Rigid3d cam_from_base;
  uint64_t frame_index = 0;
  double timestamp = 0.0;
  cubemap::Rigid3d cam_from_world;
  std::shared_ptr<const FrameFeatures> features;
  std::vector<MapPointId> points;          ///< per keypoint; kNoMapPoint where none
  std::map<KeyFrameId, int> covisibility;  ///< neighbour -> shared points
  std::optional<KeyFrameId> parent;
  std::set<KeyFrameId> children;
  std::set<KeyFrameId> loop_edges;  ///< keyframes a closed loop linked this one to
  /// For the first keyframe after a relocalization: the keyframe tracking relocalized
  /// against. Its pose came from that keyframe's place, not from the keyframe made before
  /// it, so the trajectory goes on from there (WayFrom).
  std::optional<KeyFrameId> relocalized_against;
  /// How much distances in this keyframe's frame shrank through corrections since it was
  /// made (the product of the KeyframeMove scales it took): a pose recorded relative to it
  /// has its translation divided by the change of this factor.
  double scale = 1.0;
};

/// Where a keyframe is now: its pose, and its correction scale (KeyFrame::scale).
struct KeyframePlacement {
  cubemap::Rigid3d cam_from_world;
  double scale = 1.0;
  /// The pose of a camera recorded relative to this keyframe (cam_from_keyframe) when the
  /// keyframe's scale was `scale_then`, placed where the keyframe is now.
  cubemap::Rigid3d place(const cubemap::Rigid3d& cam_from_keyframe, double scale_then) const;
};

/// A pose held relative to a keyframe (cam_from_keyframe), placed where the keyframe is now
/// (keyframe_cam_from_world) after the keyframe's frame shrank by `shrink` (distances in it
/// divided by it): the offset's translation shrinks with it. Returns cam_from_world.
cubemap::Rigid3d place_relative(cubemap::Rigid3d cam_from_keyframe, double shrink,
                                const cubemap::Rigid3d& keyframe_cam_from_world);

/// A map point: its world position and the keyframes (keypoint index) that observe it.
struct MapPoint {
  MapPointId id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  KeyFrameId reference = 0;  ///< the keyframe that created it
  std::map<KeyFrameId, size_t> observations;
  std::array<uint8_t, 32> descriptor{};  ///< the reference observation's descriptor
  int level = 0;                         ///< pyramid level of the first observation
  int face = 0;                          ///< rig face of the first observation
  double level_distance = 0.0;           ///< distance from the first observer's centre at `level`
  /// Tracking statistics (ORB-SLAM's found ratio): frames whose view the point fell in, and
  /// frames that matched it.
  uint64_t visible = 1, found = 1;
};

/// A map point's position and observations (keyframe, keypoint) in ascending keyframe order:
/// what bundle adjustment reads of it.
struct PointTrack {
  MapPointId id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::vector<std::pair<KeyFrameId, size_t>> observations;
};

/// What tracking needs of a map point to search for it in a frame.
struct TrackingPointView {
  MapPointId id = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::array<uint8_t, 32> descriptor{};
  int level = 0;
  double level_distance = 0.0;

  /// The pyramid level the point should appear at from a camera `distance` away: the first
  /// observation's level, shifted by how much nearer or farther the camera is (ORB-SLAM's
  /// PredictScale), clamped to [0, num_levels).
  int predicted_level(double distance, double scale_factor, int num_levels) const;
};

/// A keyframe's node in the pose graph: its pose and its edges, without features or points.
struct KeyframeNode {
  KeyFrameId id = 0;
  MapId map = 0;
  cubemap::Rigid3d cam_from_world;
  std::optional<KeyFrameId> parent;
  std::map<KeyFrameId, int> covisibility;
  std::set<KeyFrameId> loop_edges;
  std::optional<KeyFrameId> relocalized_against;  ///< KeyFrame::relocalized_against
  double timestamp = 0.0;                         ///< of the keyframe's frame
};

/// The map points named in a per-keypoint list (a keyframe's or frame's `points`), in
/// keypoint order, without the kNoMapPoint entries.
std::vector<MapPointId> linked_points(const std::vector<MapPointId>& per_keypoint);
/// Per keypoint of such a list, whether it names a map point (for matching that only uses
/// keypoints with points).
std::vector<char> linked_mask(const std::vector<MapPointId>& per_keypoint);

}  // namespace cubemap_slam
