#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "cubemap_slam/loop/loop_correction.h"
#include "cubemap_slam/loop/loop_detector.h"
#include "cubemap_slam/loop/loop_matching.h"
#include "cubemap_slam/loop/map_merging.h"
#include "cubemap_slam/loop/merge_reach.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/mapping/local_mapper.h"
#include "cubemap_slam/place/keyframe_database.h"
#include "cubemap_slam/rig.h"

namespace cubemap_slam {

struct LoopClosingOptions {
  bool enabled = true;  ///< LoopClosing.enabled
  LoopDetectionOptions detection;
  LoopMatchOptions matching;
  LoopCorrectionOptions correction;
  /// Merging maps of the atlas: a place of the keyframe's map recognized in another map
  /// (LoopDetection::merge_candidates) is verified as a loop is, and the two maps merge
  /// (merge_maps), then a global BA follows as after a loop. Tried before loops.
  bool merge_maps = true;
  MapMergeOptions merging;
  /// A merge must put the maps where the camera could have gone between them
  /// (check_merge_reach): refused otherwise as a look-alike place.
  MergeReachOptions merge_reach;
  /// After each closed loop or merge, a global BA in a thread of its own (stopped when another loop
  /// closes first), merged into the map with what mapping added meanwhile.
  bool global_bundle_adjustment = true;
  BundleOptions global_bundle;
  // ORB-SLAM runs 10 g2o iterations; Ceres stops at convergence, which on the block loops
  // takes more than 10 (docs/results.md), or once an iteration gains less than 1 (as local
  // mapping's BA).
  LoopClosingOptions() {
    global_bundle.max_iterations = 30;
    global_bundle.min_cost_decrease = 1.0;
    global_bundle.keep_scale = true;
  }
};

/// A loop that closed.
struct ClosedLoop {
  KeyFrameId keyframe = 0, loop_keyframe = 0;
  uint64_t frame_index = 0, loop_frame_index = 0;
  size_t inliers = 0;
  double scale = 1.0;                     ///< of the Sim(3) correction: the scale drift it removed
  bool rigid = false;  ///< an SE(3) correction in a map the rig made metric (LoopMatch::rigid)
  std::vector<size_t> neighbour_matches;  ///< LoopMatch::neighbour_matches
  /// The relative pose the loop measured (LoopMatch::keyframe_from_loop_keyframe): the loop
  /// keyframe's camera frame to the keyframe's, in the keyframe's map units.
  cubemap::Similarity3d keyframe_from_loop_keyframe;
};

/// Two maps of the atlas merged.
struct MergedMaps {
  uint64_t frame_index = 0, other_frame_index = 0;  ///< of the keyframe and its match
  MapId moved = 0, into = 0;
  size_t moved_keyframes = 0, inliers = 0, fused = 0;
  double scale = 1.0;  ///< of the Sim(3) between the two maps
  bool rigid = false;  ///< an SE(3) between two maps the rig made metric (LoopMatch::rigid)
  double seconds = 0.0;
};

struct LoopClosingStats {
  size_t keyframes = 0;  ///< examined
  size_t detected = 0;   ///< keyframes with a consistent candidate
  size_t accepted = 0;   ///< loops closed
  size_t rejected = 0;   ///< detections whose every candidate failed verification
  std::map<std::string, size_t> rejections;  ///< per candidate, why (see LoopMatchAttempt)
  size_t global_bundle_adjustments = 0;      ///< merged into the map
  size_t global_bundle_adjustments_stopped = 0;
  /// Of every global BA that ended, the scale change its solver made, the one farthest from 1
  /// (BundleResult::scale_change; undone before the merge).
  double global_bundle_scale_change = 1.0;
  std::vector<ClosedLoop> loops;
  size_t merges_detected = 0;  ///< keyframes with a consistent candidate in another map
  std::map<std::string, size_t> merge_rejections;  ///< per candidate in another map, why
  std::vector<MergedMaps> merges;
  double detection_seconds = 0.0, sim3_seconds = 0.0, correction_seconds = 0.0,
         essential_graph_seconds = 0.0, global_bundle_seconds = 0.0;
  double longest_mapping_pause_seconds = 0.0;
};

/// Loop closing (the paper's and ORB-SLAM's third thread): each keyframe local mapping has
/// processed is checked for a loop (LoopDetector), verified by a Sim(3) (match_loop), and a
/// loop closes with local mapping paused (correct_loop); then a global BA runs in its own
/// thread and is merged into the map (Map::apply_correction) with mapping paused again.
///
/// Threading: synchronous (enqueue processes at once, global BA included) or start()ed, with
/// an unbounded queue. Its own mutex guards the queue and the stats; the map and database
/// are reached through their locked members only, never under this mutex.
class LoopCloser {
 public:
  /// Keeps references, which must outlive it.
  LoopCloser(Map& map, const Rig& rig, const KeyframeDatabase& database, LocalMapper& mapper,
             const LoopClosingOptions& options = {});
  ~LoopCloser();
  LoopCloser(const LoopCloser&) = delete;
  LoopCloser& operator=(const LoopCloser&) = delete;

  void start();
  void enqueue(KeyFrameId kf);
  /// Processes what is queued, waits for a running global BA to be merged, stops the
  /// threads. Rethrows an error one of them met.
  void finish();
  LoopClosingStats stats() const;
  /// Keyframes with smaller ids were loaded from a map file (made in another run): merges
  /// take no hand-over between maps from their times. Set before the first keyframe comes.
  void set_first_keyframe_of_run(KeyFrameId kf) { first_of_run_ = kf; }

 private:
  void run();
  void process(KeyFrameId kf);
  /// `corrections`: Map::corrections() when the loop was verified.
  void close_loop(LoopMatch loop, uint64_t epoch, uint64_t corrections);
  /// Merges the maps of a match across maps; false when it was not applied.
  bool merge(LoopMatch match, uint64_t epoch, uint64_t corrections);
  /// The match's two keyframes verified again on the map as it is now (after a correction
  /// moved it since the match was verified); nullopt when they no longer match.
  std::optional<LoopMatch> verify_again(const LoopMatch& match) const;
  void stop_global_bundle();
  /// After a loop or a merge: the global BA of map `which`, in its own thread when threaded
  /// (nothing with LoopClosingOptions::global_bundle_adjustment off).
  void start_global_bundle(uint64_t epoch, MapId which);
  /// The global BA of one map of the atlas, the loop's.
  void run_global_bundle(uint64_t epoch, MapId which);

  Map& map_;
  const Rig& rig_;
  const KeyframeDatabase& database_;
  LocalMapper& mapper_;
  LoopClosingOptions options_;
  LoopDetector detector_;
  std::optional<KeyFrameId> last_loop_;
  uint64_t epoch_ = 0;
  std::atomic<KeyFrameId> first_of_run_{0};

  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<KeyFrameId> queue_;
  bool stopping_ = false;
  std::exception_ptr error_;
  LoopClosingStats stats_;
  std::thread thread_;

  std::thread global_bundle_;
  std::atomic<bool> stop_global_bundle_{false};
};

}  // namespace cubemap_slam
