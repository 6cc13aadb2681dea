#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/init/stream_initializer.h"
#include "cubemap_slam/map/frame.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/mapping/local_mapper.h"
#include "cubemap_slam/optim/map_optimization.h"
#include "cubemap_slam/optim/pose_optimization.h"
#include "cubemap_slam/rig.h"
#include "cubemap_slam/tracking/keyframe_decision.h"
#include "cubemap_slam/tracking/keyframe_matching.h"
#include "cubemap_slam/tracking/local_map.h"
#include "cubemap_slam/tracking/motion_model.h"
#include "cubemap_slam/tracking/projection_search.h"
#include "cubemap_slam/tracking/relocalization.h"

namespace cubemap_slam {

enum class TrackingState { kNotInitialized, kOk, kLost };
std::string_view state_name(TrackingState state);

/// What happened to the tracking on a frame, beyond its state.
enum class TrackingEvent {
  kNone,
  kLost,           ///< tracking was ok on the previous frame and failed on this one
  kRelocalized,    ///< lost before, found again in the map through place recognition
  kRecovered,      ///< found again by the motion model after frames without information
  kReset,          ///< lost with a map too young to relocalize in: the map was cleared
  kUninformative,  ///< too few features to track (a covered lens, a blank frame)
  kNewMap,         ///< lost where no map relocalizes: a new map of the atlas initialized
};
std::string_view event_name(TrackingEvent event);

struct TrackingOptions {
  StreamInitializerOptions initializer;
  ProjectionSearchOptions motion_search;  ///< last frame's points around the predicted pose
  ProjectionSearchOptions local_search;   ///< the local map's points around the tracked pose
  DescriptorMatchOptions reference_match;
  PoseOptimizationOptions pose;
  FeatureNoise noise;
  LocalMapOptions local_map;
  KeyframeDecisionOptions keyframes;
  size_t min_motion_matches = 20;  ///< below this the window doubles, then the model fails
  /// When the points' own descriptors find fewer than this share of the last frame's points,
  /// the rest are searched by the descriptors the last frame saw of them. On the random
  /// population (48 sequences, docs/results.md) this tracked a 10 fps corner that was lost
  /// for 6 s, and left the ATE as it was (geometric mean 0.98 of it); searching by both
  /// always tracked the corner too but cost 9 % of ATE (more points tracked, fewer keyframes).
  double seen_search_below = 0.5;
  size_t min_pose_inliers = 10;       ///< after motion-model or reference-keyframe tracking
  size_t min_local_map_inliers = 30;  ///< after tracking the local map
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
  /// A recovery (relocalization or the motion model across a blackout) is reported only once
  /// this many following frames tracked too; until then its frames are held back (state
  /// lost), and dropped if tracking fails in between.
  size_t recovery_confirmation_frames = 5;
  /// The same for the motion model across a blackout: the motion itself is evidence.
  size_t blackout_confirmation_frames = 2;
  /// A relocalization farther from the last tracked pose than the camera could have gone
  /// (reach_factor x its recent top speed x (time lost + reach_slack_s)) is a jump: it is
  /// accepted only on decisive evidence, since repeated structure elsewhere in the map can
  /// verify on its own (a kidnapped camera still relocalizes, on strong support).
  double reach_factor = 1.5;
  double reach_slack_s = 0.25;
  size_t jump_min_inliers = 150;  ///< of the relocalized pose, for a jump
  /// A relocalization within reach (as above) of one refused as a jump less than this long
  /// before is the same jump: a look-alike place verifies frame after frame as the camera
  /// moves on, and the reach from the last tracked pose grows until it takes the place in
  /// (a wrong pose 13 m off was accepted so, 1.4 s after the loss, where the look-alike had
  /// been refused on each of the 27 frames before).
  double refused_jump_memory_s = 1.0;
  double jump_min_inlier_ratio = 0.12;  ///< of the local map's points in view, for a jump
  /// Frames from a recording, not a live camera: when a frame holds less than
  /// keyframes.interrupt_ratio of its reference's points while mapping is busy or held by
  /// loop closing, tracking waits after it until mapping accepts a keyframe, so that the
  /// machine's speed does not decide whether the map keeps up with the camera. Off for a
  /// live camera (`run --realtime`), where ORB-SLAM's rule holds: tracking never waits.
  bool wait_for_mapping = true;
  size_t reset_keyframes = 5;  ///< lost with at most this many keyframes: reset, reinitialize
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

/// How one frame was tracked.
struct TrackedFrame {
  uint64_t index = 0;
  double timestamp = 0.0;
  TrackingState state = TrackingState::kNotInitialized;
  std::optional<cubemap::Rigid3d> cam_from_world;
  size_t tracked_points = 0;  ///< map points matched after the last pose optimisation
  /// The reference keyframe and the pose relative to it (for the final trajectory).
  std::optional<KeyFrameId> reference;
  cubemap::Rigid3d cam_from_reference;
  double reference_scale = 1.0;            ///< the reference's KeyFrame::scale then
  std::optional<KeyFrameId> new_keyframe;  ///< set when this frame became a keyframe
  MapId map = 0;  ///< the map of the atlas it is posed in (set by SlamSystem::track)
  /// On the frame that completed the initialization: the earlier frames that got their
  /// pose only now, in order: the first frame of the pair (the world origin, the first
  /// keyframe) and the frames between the pair that track against the initial map. On the
  /// frame that confirmed a recovery: the frames held back since it.
  std::vector<TrackedFrame> earlier;
  std::string note;  ///< why initialization or tracking failed, when it did
  TrackingEvent event = TrackingEvent::kNone;
  /// Seconds tracking waited after this frame for mapping to accept keyframes
  /// (TrackingOptions::wait_for_mapping).
  double mapping_wait_s = 0.0;
  /// Set when relocalization was attempted on this frame.
  std::optional<RelocalizationResult> relocalization;
  /// Per keypoint, on a tracked frame (for a viewer): kKeypointMatched to a map point,
  /// kKeypointOutlier (matched by the local map's search, cut by the pose optimisation), or
  /// kKeypointFree (not matched: where new points may come from). Empty when not tracked.
  std::vector<uint8_t> keypoint_states;
};
inline constexpr uint8_t kKeypointFree = 0, kKeypointMatched = 1, kKeypointOutlier = 2;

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
  /// Tracks a frame on an initialized map while holding the map's gate shared.
  TrackedFrame track_in_steady_map(const Frame& frame);
  /// Tracks a frame taken between the initial pair against the initial map's `points` from
  /// `guess`.
  TrackedFrame track_against_initial_map(const Frame& frame, const cubemap::Rigid3d& guess,
                                         const std::vector<MapPointId>& points,
                                         KeyFrameId reference);
  /// `across_blackout`: the prediction spans frames without information; the reference
  /// keyframe's neighbourhood is searched besides the last frame's points.
  bool track_with_motion_model(Frame& frame, bool across_blackout = false);
  bool track_reference_keyframe(Frame& frame, const cubemap::Rigid3d& guess);
  /// The last frame's points searched (in a wide window) from the last frame's pose: the
  /// first frame after a relocalization, before the motion model has a velocity.
  bool track_from_last_pose(Frame& frame);
  /// `recovery`: the pose comes from a recovery (or follows a relocalization closely) and
  /// must pass min_recovery_inliers / min_recovery_inlier_ratio, not the everyday bounds.
  bool track_local_map(Frame& frame, bool recovery);
  /// Relocalization and the local map's confirmation; on success the frame has its pose.
  bool relocalize(Frame& frame, TrackedFrame& result);
  void decide_keyframe(const Frame& frame, TrackedFrame& result);
  /// Makes the tracked frame a keyframe, reports it in `result` and lists it for the mapper
  /// (handed over once the frame is done: the mapper may wait, and the gate is held).
  /// `relocalized_against`: the keyframe a confirmed relocalization placed the frame from.
  void insert_keyframe(const Frame& frame, TrackedFrame& result,
                       std::optional<KeyFrameId> relocalized_against = std::nullopt);
  /// After loop closing corrected the map: the last frame's pose re-anchored on its
  /// reference keyframe as it is now, so that the motion model predicts in the new frame.
  void follow_map_corrections();
  /// Clears the map, the database and the mapper's state; the stream initializes again.
  void reset();
  /// Forgets every frame before (the tracker's own state only).
  void reset_state();
  /// Holds a recovered frame back, or releases the held frames once confirmed.
  TrackedFrame confirm_recovery(TrackedFrame result, bool recovered);
  struct PendingRecovery {
    TrackingEvent event = TrackingEvent::kNone;
    std::optional<RelocalizationResult> relocalization;
    std::vector<TrackedFrame> frames;
  };

  Map& map_;
  const Rig& rig_;
  LocalMapper& mapper_;
  TrackingOptions options_;
  StreamInitializer initializer_;
  MotionModel motion_;
  TrackingState state_ = TrackingState::kNotInitialized;
  std::optional<Frame> last_frame_;  ///< the last frame tracked
  std::optional<KeyFrameId> reference_;
  uint64_t last_keyframe_index_ = 0;
  KeyframeDatabase* database_ = nullptr;
  std::unique_ptr<Relocalizer> relocalizer_;
  std::optional<uint64_t> last_relocalization_index_;
  std::optional<PendingRecovery> pending_;
  /// Camera centres of the last tracked frames with their times (for the top speed).
  using Centres = std::deque<std::pair<double, Eigen::Vector3d>>;
  Centres recent_centres_;
  /// The same of the other maps of the atlas, as they were when tracking left them: a
  /// relocalization into one of them is a jump unless within reach of where the camera was
  /// last seen in it.
  std::map<MapId, Centres> centres_in_other_maps_;
  /// The last relocalization refused as a jump: its time and camera centre.
  std::optional<std::pair<double, Eigen::Vector3d>> refused_jump_;
  double last_local_map_ratio_ = 0.0;  ///< inliers / points in view of the last local map
  std::vector<char> last_outliers_;    ///< per keypoint, cut by the last local map's optimisation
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
