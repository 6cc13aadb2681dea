#pragma once

#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>

#include "cubemap/camera_models/camera_model.h"
#include "cubemap_slam/features/deferred_features.h"
#include "cubemap_slam/features/orb_extractor.h"
#include "cubemap_slam/io/map_file.h"
#include "cubemap_slam/loop/loop_closer.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/mapping/local_mapper.h"
#include "cubemap_slam/place/keyframe_database.h"
#include "cubemap_slam/place/vocabulary.h"
#include "cubemap_slam/rig.h"
#include "cubemap_slam/settings.h"
#include "cubemap_slam/tracking/tracker.h"
#include "cubemap_slam/trajectory_recorder.h"

namespace cubemap_slam {

/// Where one frame's time went, seconds.
struct FrameTiming {
  double remap = 0.0;     ///< fisheye -> rig faces
  double features = 0.0;  ///< ORB on the faces
  /// the tracker, waits for mapping included (a full queue, TrackingOptions::wait_for_mapping)
  double tracking = 0.0;
  double mapping_wait = 0.0;  ///< of tracking: waiting for mapping after the frame
  double total() const { return remap + features + tracking; }
};

/// A frame rendered into the rig and described, ready for tracking (SlamSystem::prepare).
struct PreparedFrame {
  std::shared_ptr<const FrameFeatures> features;
  /// The partner cameras' (SystemOptions::partners), described when tracking first needs
  /// them; null where a partner's frame is missing.
  std::vector<std::shared_ptr<const DeferredFeatures>> partner_features;
  double remap = 0.0;       ///< seconds
  double features_s = 0.0;  ///< seconds
};

struct FrameReport {
  TrackedFrame tracked;
  FrameTiming timing;
  size_t keypoints = 0;
  std::shared_ptr<const FrameFeatures> features;  ///< the frame's (tracked.keypoint_states')
};

struct SystemOptions {
  /// false: local mapping runs inside process() (deterministic), keyframes >= 3 frames apart
  bool mapping_thread = true;
  TrackingOptions tracking;
  LocalMappingOptions mapping;
  /// Place recognition: with a vocabulary, keyframes go into a keyframe database and a lost
  /// track relocalizes; without one, it recovers only through the reference keyframe.
  std::shared_ptr<const Vocabulary> vocabulary;
  /// Loop closing (needs the vocabulary): its own thread with the mapping thread, inside
  /// process() without.
  LoopClosingOptions loop_closing;
  /// Localization in a loaded map (load_map): tracking only, no keyframes, no mapping, no
  /// loop closing.
  bool localization_only = false;
  /// A partner camera of the tracked one: another camera of the rig at partner_from_cam
  /// (x_partner = partner_from_cam * x_cam) whose frames prepare() takes beside the camera's,
  /// a stereo partner or any camera whose view overlaps the tracked one's. With partners, each
  /// map starts from one stereo frame, metric, and keyframes get the partners' keyframes
  /// (TrackingOptions::partners); the camera alone is tracked. Needs the cube rig.
  struct PartnerCamera {
    cubemap::CameraModel camera;
    cubemap::Rigid3d partner_from_cam;
  };
  std::vector<PartnerCamera> partners;  ///< camera k of the rig at k - 1
  /// A global BA of every keyframe and point once mapping and loop closing are done (finish()),
  /// the first keyframe fixed and the map's scale kept, in two rounds of half the iterations
  /// with the outlier observations removed after each; not in localization.
  bool final_bundle_adjustment = true;
  BundleOptions final_bundle = final_bundle_defaults();
  static BundleOptions final_bundle_defaults() {
    BundleOptions o;
    o.max_iterations = 20;
    o.min_cost_decrease = 1.0;  // as local mapping's BA
    o.keep_scale = true;
    return o;
  }
};

/// What the final global BA did (ran false: off, localization, or fewer than two keyframes).
struct FinalBundleStats {
  bool ran = false;
  bool success = false;
  int iterations = 0;
  size_t keyframes = 0, points = 0;
  double initial_cost = 0.0, final_cost = 0.0;
  double scale_change = 1.0;        ///< the solver's walk of the scale, undone (BundleResult)
  size_t outlier_observations = 0;  ///< removed after each round
  double seconds = 0.0;
};

/// The options a Settings file asks for (metrics, ORB, initializer) on top of the defaults.
SystemOptions system_options(const Settings& settings, bool mapping_thread);

/// The monocular cubemap SLAM pipeline for one camera: rig rendering, ORB on the faces, the
/// tracker, the local mapper and loop closing (threads of their own unless disabled), around
/// one Map. Loop closing gets each keyframe local mapping has processed.
class SlamSystem {
 public:
  SlamSystem(const cubemap::CameraModel& camera, const Settings& settings,
             const SystemOptions& options);
  ~SlamSystem();

  /// Tracks the next 8-bit gray fisheye frame (the camera's size): prepare() then track().
  FrameReport process(const cv::Mat& fisheye_gray, uint64_t index, double timestamp);
  /// The front end of a frame: the rig's faces and their features. Touches no SLAM state, so
  /// it may run on another thread while track() handles the frame before (a pipeline);
  /// throws std::invalid_argument for an image that is not 8-bit gray of the camera's size.
  PreparedFrame prepare(const cv::Mat& fisheye_gray) const;
  /// The same with the partner cameras' frames of the same instant, one per partner
  /// (SystemOptions::partners; an empty image leaves the frame without that partner's
  /// features). The partners' faces and features are made only when tracking asks for them
  /// (DeferredFeatures). Throws std::invalid_argument for a partner image not of its camera's
  /// size, or another number of images than partners.
  PreparedFrame prepare(const cv::Mat& fisheye_gray,
                        const std::vector<cv::Mat>& partner_grays) const;
  /// How many partner cameras the system has (SystemOptions::partners).
  size_t num_partners() const { return partners_.size(); }
  /// How many of the six cube directions (camera 0's ±x, ±y, ±z) the faces of camera 0 and
  /// its partners look along: 6 for two back-to-back fisheyes beyond 180 degrees.
  int cube_directions() const;
  /// Tracks a prepared frame; frames must come in order.
  FrameReport track(PreparedFrame frame, uint64_t index, double timestamp);
  /// What this system's maps are built with (camera, rig, ORB pyramid, vocabulary).
  MapProvenance provenance() const;
  /// The map as it is, with its provenance (for write_map_file). Call after finish() for the
  /// final map.
  SavedMap saved_map() const;
  /// Starts from a saved map, before the first frame: the map's keypoints get their bearings
  /// from the rig, the keyframe database is rebuilt from the keyframes' features, and the
  /// first frames relocalize in the map. Throws std::invalid_argument with a one-line reason
  /// when the map was built with another camera, rig, pyramid or vocabulary, or when this
  /// system has no vocabulary to relocalize with.
  void load_map(SavedMap saved);
  /// Lets local mapping and loop closing finish their queues (and a running global BA), stops
  /// their threads (rethrowing an error of theirs), then runs the final global BA once.
  void finish();
  FinalBundleStats final_bundle_stats() const { return final_bundle_stats_; }
  /// trajectory() as it was before the final global BA (empty when it did not run).
  const Trajectory& trajectory_before_final_bundle() const { return before_final_bundle_; }

  const Map& map() const { return map_; }
  const Rig& rig() const { return *rig_; }
  /// The map of the atlas that holds the oldest keyframe (the first map, or the one it was
  /// merged into): the run's map, whose frames trajectory() gives.
  MapId main_map() const;
  /// The maps of the atlas that hold keyframes, ascending.
  std::vector<MapId> maps() const { return map_.map_ids(); }
  /// Every frame tracked in the main map (or later merged into it), where it is now.
  Trajectory trajectory() const { return recorder_.frames(map_, main_map()); }
  /// The frames of one map of the atlas, in its own frame.
  Trajectory trajectory(MapId which) const { return recorder_.frames(map_, which); }
  /// The frames tracked in the main map as tracking estimated them then (before later
  /// corrections).
  Trajectory online_trajectory() const { return recorder_.online_frames(map_, main_map()); }
  /// The main map's keyframes.
  Trajectory keyframe_trajectory() const { return TrajectoryRecorder::keyframes(map_, main_map()); }
  LocalMappingStats mapping_stats() const { return mapper_->stats(); }
  /// Empty stats without loop closing.
  LoopClosingStats loop_closing_stats() const {
    return loop_closer_ ? loop_closer_->stats() : LoopClosingStats{};
  }
  bool loop_closing() const { return loop_closer_ != nullptr; }
  bool final_bundle_adjustment() const { return final_bundle_adjustment_; }
  /// The keyframe database; null without a vocabulary.
  const KeyframeDatabase* database() const { return database_.get(); }

 private:
  void stop_threads();
  void run_final_bundle();

  cubemap::CameraModel camera_;
  std::unique_ptr<Rig> rig_;
  std::unique_ptr<OrbExtractor> extractor_;
  /// A partner camera's model, cube faces (the camera's size), extractor and pose from the
  /// tracked camera.
  struct Partner {
    cubemap::CameraModel camera;
    std::unique_ptr<Rig> rig;
    std::unique_ptr<OrbExtractor> extractor;
    cubemap::Rigid3d partner_from_cam;
  };
  std::vector<Partner> partners_;
  Map map_;
  std::shared_ptr<const Vocabulary> vocabulary_;
  std::unique_ptr<KeyframeDatabase> database_;  ///< outlives the mapper and the tracker
  std::unique_ptr<LocalMapper> mapper_;
  std::unique_ptr<LoopCloser> loop_closer_;  ///< fed by the mapper; stopped after it
  std::unique_ptr<Tracker> tracker_;
  TrajectoryRecorder recorder_;
  bool final_bundle_adjustment_ = false;
  BundleOptions final_bundle_;
  FeatureNoise noise_;
  bool finished_ = false;
  FinalBundleStats final_bundle_stats_;
  Trajectory before_final_bundle_;
};

}  // namespace cubemap_slam
