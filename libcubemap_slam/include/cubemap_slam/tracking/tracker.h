#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/init/rig_initializer.h"
#include "cubemap_slam/init/stereo_initializer.h"
#include "cubemap_slam/init/stream_initializer.h"
#include "cubemap_slam/map/frame.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/mapping/local_mapper.h"
#include "cubemap_slam/optim/map_optimization.h"
#include "cubemap_slam/optim/pose_optimization.h"
#include "cubemap_slam/rig.h"
#include "cubemap_slam/tracking/camera_reach.h"
#include "cubemap_slam/tracking/frame_tracking.h"
#include "cubemap_slam/tracking/keyframe_decision.h"
#include "cubemap_slam/tracking/keyframe_matching.h"
#include "cubemap_slam/tracking/local_map.h"
#include "cubemap_slam/tracking/motion_model.h"
#include "cubemap_slam/tracking/projection_search.h"
#include "cubemap_slam/tracking/recovery_confirmation.h"
#include "cubemap_slam/tracking/relocalization.h"
#include "cubemap_slam/tracking/tracked_frame.h"

namespace cubemap_slam {

/// The tracker's options: the steps that give a frame its first pose (FrameTrackingOptions),
/// the local map and its checks, keyframes, recovery and relocalization, the atlas.
struct TrackingOptions : FrameTrackingOptions {
  StreamInitializerOptions initializer;
  /// The rig's partner cameras: camera k's pose from the tracked camera 0 at partners[k - 1]
  /// (x_k = partners[k - 1] * x_0); empty, a monocular camera. With partners, a map (the
  /// first, or a new one of the atlas) starts from one frame whose features and a partner's
  /// give enough stereo points (the partner with the most), metric and at once; frames without
  /// them go to the monocular initializer, and where it fails too, to the rig's own (the rig's
  /// motion between two frames: a start that only turns). Every keyframe gets the partners'
  /// keyframes.
  std::vector<cubemap::Rigid3d> partners;
  StereoInitializerOptions stereo;       ///< how partners are matched
  RigStreamInitializerOptions rig_initializer;
  /// The partners' faces join a frame's local-map tracking (their matches on the same pose
  /// through the rig) when camera 0 matched fewer of the local map's points than this
  /// (SIZE_MAX: every frame; 0: never). Their features are then described for the frame.
  /// Chosen on 15 rendered rig sequences (8 stereo, 3 three-camera, 4 back-to-back; SE(3)
  /// ATE summed 5.50 / 4.60 / 3.75 / 4.73 / 4.82 % at 70 / 100 / 150 / 200 / 300; at 0 a
  /// random stereo sequence lost its scale, SE(3) 22 %, and back-to-back rigs that start
  /// turning lost track: docs/results.md).
  size_t partner_tracking_below = 150;
  ProjectionSearchOptions local_search;  ///< the local map's points around the tracked pose
  LocalMapOptions local_map;
  KeyframeDecisionOptions keyframes;
  /// After a recovery (reference-keyframe matching when the motion model failed, or
  /// relocalization) and for `frames_after_relocalization` frames after a relocalization:
  /// the local map must confirm the pose with this many inliers (ORB-SLAM: 50).
  size_t min_recovery_inliers = 50;
  /// Inliers of the local map as a share of its points that project into the frame's faces:
  /// a pose the map supports matches a fair part of what it should see, a wrong one near its
  /// neighbourhood only a few percent, however many points that is. Every local point whose
  /// bearing lands on a face counts, and a 190 deg lens has nearly all of them in view: on the
  /// random population (48 seeds, threaded) correctly tracked frames measured >= 2.2 % (p1
  /// 3.7 %, median 10.6 %, 32624 frames), and 0.02 lost 2005's track three times with 98-114
  /// inliers of 4000-5241 points in view; hence half of that, 2.2x below the lowest measured.
  /// No wrong pose reached this check in the population or the relocalization tests (a
  /// kidnapped frame fails before, on the motion model's matches).
  double min_local_map_inlier_ratio = 0.01;
  double min_recovery_inlier_ratio = 0.05;  ///< the same after a recovery
  uint64_t frames_after_relocalization = 10;
  size_t min_informative_keypoints = 50;  ///< fewer: the frame is reported, not tracked
  /// After frames without information (a covered lens), the motion model's prediction
  /// across the blackout is tried first, for blackouts up to this long (seconds).
  double max_blackout_prediction_s = 3.0;
  RecoveryConfirmationOptions confirmation;
  CameraReachOptions reach;  ///< when a relocalized pose is a jump
  /// Frames from a recording, not a live camera: when a frame holds less than
  /// keyframes.interrupt_ratio of its reference's points while mapping is busy or held by
  /// loop closing, tracking waits after it until mapping accepts a keyframe, so that the
  /// machine's speed does not decide whether the map keeps up with the camera. Off for a
  /// live camera (`run --realtime`), where ORB-SLAM's rule holds: tracking never waits.
  bool wait_for_mapping = true;
  /// Lost with at most this many keyframes (instants: a rig's partner keyframes not counted):
  /// reset, reinitialize.
  size_t reset_keyframes = 5;
  /// Atlas (ORB-SLAM3's): while lost, every frame that no map relocalizes also goes to the
  /// initializer, and once it initializes, a new map starts there and becomes active; the
  /// maps made before are kept, and relocalization may land in any of them (a relocalization
  /// into a map other than the one tracking was lost in must pass the jump's decisive
  /// support). A young map lost (reset_keyframes) is discarded alone. Off: a lost track only
  /// relocalizes, and a reset clears everything.
  bool atlas = true;
  /// Localization in a map made before: no keyframe is made and the map is never reset;
  /// a lost track relocalizes.
  bool localization_only = false;
  RelocalizationOptions relocalization;
  TrackingOptions() {
    local_search.radius_px = 4.0;
    local_search.ratio = 0.8;
  }
};

/// The tracking thread's logic (ORB-SLAM's Tracking, cut into units): initialization from
/// the stream, then per frame the constant-velocity model with a projection search across
/// faces (or, when it fails, descriptor matching against the reference keyframe), pose
/// optimisation, the local map, pose optimisation again, and the keyframe decision. New
/// keyframes go to the local mapper. A recovery through the reference keyframe must pass the
/// local map's check with min_recovery_inliers. When lost, each frame tries relocalization
/// through the keyframe database (with one; without, reference-keyframe matching from the
/// last pose under the same check); lost with a young map, the map is reset and the stream
/// initialized again. Frames with too few features are reported and not tracked.
class Tracker {
 public:
  /// Keeps references to map, rig, mapper and the database (optional: without it there is no
  /// relocalization), which must outlive the tracker.
  Tracker(Map& map, const Rig& rig, LocalMapper& mapper, const TrackingOptions& options = {},
          KeyframeDatabase* database = nullptr);

  TrackedFrame track(const Frame& frame);
  TrackingState state() const { return state_; }
  /// The map was filled from a saved one before the first frame: tracking starts lost, so
  /// the first frames relocalize in it.
  void start_in_loaded_map();

 private:
  TrackedFrame initialize(const Frame& frame);
  /// A new map from one stereo frame (TrackingOptions::stereo); empty when it has too few
  /// stereo points.
  std::optional<TrackedFrame> initialize_from_stereo(const Frame& frame);
  /// A new map of the atlas when there are keyframes already (the old maps are kept).
  void begin_new_map(TrackedFrame& result);
  /// Tracking goes on from a new map's keyframe `kf`, which `frame` is.
  void start_on_keyframe(const Frame& frame, KeyFrameId kf, TrackedFrame& result);
  /// Tracks a frame on an initialized map while holding the map's gate shared.
  TrackedFrame track_in_steady_map(const Frame& frame);
  /// The steps of a frame while tracking is ok: the motion model, the last pose, the
  /// reference keyframe, then the local map; a frame they all fail may relocalize at once.
  bool track_while_ok(Frame& frame, TrackedFrame& result);
  /// The steps of a frame while lost: the motion model across a blackout, relocalization.
  bool track_while_lost(Frame& frame, TrackedFrame& result);
  /// `recovery`: the pose comes from a recovery (or follows a relocalization closely) and
  /// must pass min_recovery_inliers / min_recovery_inlier_ratio, not the everyday bounds.
  /// `every_camera`: the partners are searched whatever camera 0 matched.
  bool track_local_map(Frame& frame, bool recovery, bool every_camera = false);
  /// Relocalization and the local map's confirmation, weighed against the camera's reach; on
  /// success the frame has its pose.
  /// The partners' matches of the local map's points for the frame's pose
  /// (frame.partner_points), when camera 0 matched too few (partner_tracking_below) or
  /// `always`; their points in view join `visible`.
  void search_partners(Frame& frame, const std::vector<MapPointId>& local,
                       std::vector<MapPointId>* visible, bool always = false);
  /// Scales a monocular initialization on a rig to metres by its frames' stereo depths
  /// (metric_scale); false without partners or with too few depths.
  bool make_metric(StreamInitialization& init) const;
  /// A new map from the rig's own initialization (RigStreamInitializer) that `frame` completed.
  TrackedFrame initialize_from_rig(const Frame& frame, const RigStreamInitialization& init);
  /// Reports the first frame of a new two-keyframe map (kf1) in result.earlier, then the frames
  /// offered between the pair, tracked against the initial map from interpolated poses (on
  /// `every_camera` of the rig, or camera 0's alone).
  void report_initial_frames(const Frame& first, KeyFrameId kf1, KeyFrameId kf2,
                             const std::vector<Frame>& between, bool every_camera,
                             TrackedFrame& result);
  void reset_initializers() {
    initializer_.reset();
    rig_initializer_.reset();
  }
  bool relocalize(Frame& frame, TrackedFrame& result);
  /// A confirmed relocalization in another map of the atlas makes that map active.
  void follow_into_landed_map();
  void decide_keyframe(const Frame& frame, TrackedFrame& result);
  /// Makes the tracked frame a keyframe, reports it in `result` and lists it for the mapper
  /// (handed over once the frame is done: the mapper may wait, and the gate is held).
  /// `relocalized_against`: the keyframe a confirmed relocalization placed the frame from.
  void insert_keyframe(const Frame& frame, TrackedFrame& result,
                       std::optional<KeyFrameId> relocalized_against = std::nullopt);
  /// With partner cameras: keyframe `kf` (made of `frame`) gets a keyframe of each partner
  /// (but `skip`, 1-based, 0 for none) that sees at least min_keyframe_points of the local
  /// map's points (projected with the rig's pose), observing them.
  void add_stereo_partners(KeyFrameId kf, const Frame& frame, uint32_t skip = 0);
  /// After loop closing corrected the map: the last frame's pose re-anchored on its
  /// reference keyframe as it is now, so that the motion model predicts in the new frame.
  void follow_map_corrections();
  /// Discards the young active map (discard_active_map); the stream initializes again.
  void reset();
  /// Forgets every frame before (the tracker's own state only).
  void reset_state();

  Map& map_;
  const Rig& rig_;
  LocalMapper& mapper_;
  TrackingOptions options_;
  StreamInitializer initializer_;
  RigStreamInitializer rig_initializer_;
  std::optional<MapId> rig_pair_map_;  ///< the map the rig's own initialization started
  MotionModel motion_;
  TrackingState state_ = TrackingState::kNotInitialized;
  std::optional<Frame> last_frame_;  ///< the last frame tracked
  std::optional<KeyFrameId> reference_;
  uint64_t last_keyframe_index_ = 0;
  KeyframeDatabase* database_ = nullptr;
  std::unique_ptr<Relocalizer> relocalizer_;
  std::optional<uint64_t> last_relocalization_index_;
  RecoveryConfirmation confirmation_;  ///< a recovery's frames held back until confirmed
  CameraReach reach_;                  ///< where the camera was seen, per map
  double last_local_map_ratio_ = 0.0;  ///< inliers / points in view of the last local map
  std::vector<char> last_outliers_;    ///< per keypoint, cut by the last local map's optimisation
  /// The points of the last local map and the frame it was built for (a keyframe's partner
  /// cameras search them).
  std::optional<std::pair<uint64_t, std::vector<MapPointId>>> last_local_points_;
  /// The last tracked frame's reference keyframe, its pose relative to it and the
  /// reference's correction scale then.
  struct Anchor {
    KeyFrameId reference = 0;
    cubemap::Rigid3d cam_from_reference;
    double scale = 1.0;
  };
  std::optional<Anchor> last_anchor_;
  uint64_t seen_corrections_ = 0;             ///< Map::corrections() when last looked at
  std::vector<KeyFrameId> keyframes_to_map_;  ///< inserted by this frame, for the mapper
  bool wait_for_mapping_ = false;  ///< this frame asks to wait for mapping once it is done
};

}  // namespace cubemap_slam
