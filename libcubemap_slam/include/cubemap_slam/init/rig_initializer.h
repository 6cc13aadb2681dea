#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cubemap/generalized_relative_pose.h"
#include "cubemap_slam/map/frame.h"
#include "cubemap_slam/optim/bundle_adjustment.h"
#include "cubemap_slam/rig.h"

namespace cubemap_slam {

/// How two frames of a multi-camera rig start a metric map from the rig's own motion
/// (non-central relative pose): for rigs whose cameras barely overlap at one instant, such as
/// two back-to-back fisheyes, where the stereo start has too few points, and for a start that
/// only turns, where a single camera has no parallax.
struct RigInitializerOptions {
  /// Match window around the bearing the predicted rotation moves a keypoint to, as a fraction
  /// of the face size.
  double search_radius_fraction = 0.15;
  int max_descriptor_distance = 50;  ///< ORB-SLAM's TH_LOW
  double ratio = 0.9;                ///< best / second-best distance
  size_t min_matches = 100;          ///< over every pair of cameras
  /// A point is kept when two of its views from different centres see it at least this far
  /// apart: at 3 cm between the cameras, 0.5 degrees is 3.4 m away.
  double min_parallax_degrees = 0.5;
  /// Points that camera 0 sees and another camera sees as well, with the parallax from the
  /// cameras' offsets alone (their depth is metric whatever the motion), needed for a map.
  size_t min_points = 60;
  double sigma_px = 1.0;            ///< feature noise at level 0
  double level_scale_factor = 1.2;  ///< sigma grows by this per pyramid level
  cubemap::GeneralizedRelativePoseOptions pose;
  BundleOptions bundle;
  RigInitializerOptions() {
    pose.solver = cubemap::GeneralizedRelativePoseSolver::kGeneralizedEigensolver;
  }
  void validate() const;
};

/// One rig frame's features: camera 0's at 0, partner k's at k (null where the partner's
/// frame is missing), all measured on the rig's faces (Frame::camera_features).
using RigFrameFeatures = std::vector<std::shared_ptr<const FrameFeatures>>;

/// A keypoint of camera `camera` in frame 1 (`frame` 0) or frame 2 (`frame` 1).
struct RigKeypoint {
  int frame = 0;
  uint32_t camera = 0;
  size_t keypoint = 0;
};

/// A point of a rig's initial map and the keypoints that see it (at most one per camera and
/// frame).
struct RigInitialPoint {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  ///< world: camera 0 in frame 1
  std::vector<RigKeypoint> views;
};

/// The rig's two-view initialization: frame 1's body (camera 0) is the world; the unit is the
/// rig's (metric).
struct RigTwoViewInitialization {
  bool success = false;
  std::string reason;                 ///< why it failed (empty on success)
  cubemap::Rigid3d body2_from_body1;  ///< camera 0 in frame 2, from the world
  /// The rotation the rig's RANSAC found, also when too few points followed (the next
  /// attempt's prediction).
  std::optional<Eigen::Quaterniond> rotation;
  std::vector<RigInitialPoint> points;
  size_t candidate_matches = 0;
  size_t cross_camera_points = 0;  ///< points camera 0 and another camera see
};

/// Builds a rig's initial map from two of its frames: every camera of frame 1 matched to every
/// camera of frame 2 around the bearings `rotation_prior` (body2_from_body1's rotation) moves
/// its keypoints to, the rig's motion by non-central relative pose (OpenGV's eigensolver inside
/// our RANSAC) on the matches, points triangulated from views of different centres with enough
/// parallax, and a bundle adjustment of frame 2's pose and the points through the rig's
/// extrinsics (cam_from_body[k]: camera k from camera 0). Succeeds with min_points points seen
/// by camera 0 and another camera that have the parallax from the cameras' offsets alone (the
/// rig turned, not moved: a translation the matches leave open, as before a far scene, gives
/// any parallax). Failure is a reason, never an exception.
RigTwoViewInitialization initialize_rig_two_view(const Rig& rig,
                                                 const std::vector<cubemap::Rigid3d>& cam_from_body,
                                                 const RigFrameFeatures& frame1,
                                                 const RigFrameFeatures& frame2,
                                                 const Eigen::Quaterniond& rotation_prior,
                                                 const RigInitializerOptions& options = {});

struct RigStreamInitializerOptions {
  size_t min_keypoints = 100;   ///< a frame with fewer on camera 0 cannot start one
  uint64_t max_frame_gap = 90;  ///< the first frame is replaced after this many failures
  RigInitializerOptions two_view;
};

/// A successful rig initialization and the two frames it joins.
struct RigStreamInitialization {
  RigTwoViewInitialization result;
  Frame first, second;
  std::vector<Frame> between;  ///< the frames offered between the two, in order
};

/// The rig's initialization driven by the stream: the first usable frame is kept and each
/// following one tried against it, the rotation predicted from the last attempt (a turn
/// carries the keypoints far from where they were); the first frame is replaced when too few
/// matches remain or after max_frame_gap frames.
class RigStreamInitializer {
 public:
  RigStreamInitializer(const Rig& rig, std::vector<cubemap::Rigid3d> partners,
                       const RigStreamInitializerOptions& options = {});
  /// Offers the next frame (its partners' features are computed); the initialization once one
  /// succeeds. Always empty without partners.
  std::optional<RigStreamInitialization> add(const Frame& frame);
  const std::string& last_failure() const { return last_failure_; }
  void reset();

 private:
  const Rig& rig_;
  std::vector<cubemap::Rigid3d> cam_from_body_;  ///< identity, then the partners
  RigStreamInitializerOptions options_;
  std::optional<Frame> first_;
  std::vector<Frame> between_;
  Eigen::Quaterniond prediction_ = Eigen::Quaterniond::Identity();
  std::string last_failure_;
};

}  // namespace cubemap_slam
