#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "cubemap_slam/map/map.h"
#include "cubemap_slam/mapping/map_culling.h"
#include "cubemap_slam/mapping/point_creation.h"
#include "cubemap_slam/mapping/point_fusion.h"
#include "cubemap_slam/optim/bundle_adjustment.h"
#include "cubemap_slam/optim/map_optimization.h"
#include "cubemap_slam/place/keyframe_database.h"
#include "cubemap_slam/rig.h"

namespace cubemap_slam {

struct LocalMappingOptions {
  size_t queue_capacity = 3;             ///< keyframes waiting; tracking blocks beyond this
  size_t triangulation_neighbours = 20;  ///< covisible keyframes new points are made with
  size_t fusion_neighbours = 10;         ///< covisible keyframes fused with (plus their best 5)
  size_t bundle_neighbours = 20;         ///< covisible keyframes free in local BA
  /// Keyframes held fixed in local BA: the other observers of the free keyframes' points
  /// that share most of them, at most this many. ORB-SLAM holds them all; on ground mapped
  /// lap after lap they grow with the laps (100 on a small block's eighth lap), and the
  /// BA's time with them.
  size_t max_fixed_keyframes = 30;
  bool cull_keyframes = true;
  FeatureNoise noise;
  PointCreationOptions creation;
  FusionOptions fusion;
  PointCullingOptions point_culling;
  KeyframeCullingOptions keyframe_culling;
  BundleOptions bundle;  ///< its metric is the one of every local BA
  /// Local BA: at most 10 iterations (ORB-SLAM: 5 + 10), Ceres' relative 1e-6 cost tolerance
  /// (1e-4 lost block_left's track in a corner), and done once an iteration gains less than 1
  /// in absolute terms (whitened cost; chosen on the 48-seed population: ATE and tracking as
  /// without it, 9 % less CPU per keyframe).
  LocalMappingOptions() {
    bundle.max_iterations = 10;
    bundle.min_cost_decrease = 1.0;
  }
};

/// What local mapping did so far.
struct LocalMappingStats {
  size_t keyframes = 0;
  size_t points_created = 0;
  size_t points_culled = 0;
  size_t fused = 0;
  size_t outlier_observations = 0;
  size_t keyframes_culled = 0;
  size_t bundle_adjustments = 0;
  double seconds = 0.0;  ///< time spent processing keyframes, of which:
  double creation_seconds = 0.0, fusion_seconds = 0.0, bundle_seconds = 0.0, culling_seconds = 0.0;
  double database_seconds = 0.0;             ///< words of the keyframes, into the keyframe database
  std::vector<double> keyframe_seconds;      ///< each keyframe's time, in order
  std::vector<double> keyframe_cpu_seconds;  ///< ... and the mapping thread's CPU time on it
};

/// Local mapping (the paper's and ORB-SLAM's second thread): for each new keyframe, in
/// order, it computes the keyframe's words into the keyframe database (when there is one),
/// connects the keyframe in the covisibility graph, culls recent points that did
/// not hold, triangulates new points with covisible keyframes, fuses duplicates, runs local
/// BA with per-face costs, removes outlier observations and culls redundant keyframes.
///
/// Threading: run synchronously (enqueue processes on the caller's thread) or start() a
/// thread that takes keyframes from a bounded queue. All map access goes through Map's
/// locked members; the mapper holds no reference into the map between calls.
class LocalMapper {
 public:
  /// Keeps references to `map`, `rig` and `database` (optional), which must outlive the mapper.
  LocalMapper(Map& map, const Rig& rig, const LocalMappingOptions& options = {},
              KeyframeDatabase* database = nullptr);
  ~LocalMapper();
  LocalMapper(const LocalMapper&) = delete;
  LocalMapper& operator=(const LocalMapper&) = delete;

  /// Starts the mapping thread; without it, enqueue processes each keyframe at once.
  void start();
  /// Hands over a keyframe. With the thread running, waits while the queue is full (and
  /// asks the running local BA to stop early so that mapping catches up).
  void enqueue(KeyFrameId kf);
  /// True when mapping has nothing queued and is not processing (ORB-SLAM's AcceptKeyFrames).
  bool idle() const;
  /// Asks the local BA running now, if any, to stop at its next iteration: tracking needs a
  /// keyframe and mapping is busy (ORB-SLAM's InterruptBA). Does not wait.
  void interrupt_bundle();
  /// Waits until mapping accepts keyframes again (idle and not paused by loop closing), for a
  /// tracker that would otherwise run past the end of its map. Returns at once without the
  /// thread or while finishing; rethrows an error the thread met.
  void wait_until_accepting();
  /// Processes what is queued, then stops the thread. Rethrows an error the thread met.
  void finish();
  /// Loop closing's hold on mapping (ORB-SLAM's RequestStop): asks a running local BA to stop,
  /// waits until the keyframe in hand is done, and keeps queued keyframes waiting until
  /// resume(). Without the thread it returns at once. Called by one thread at a time.
  void pause();
  void resume();
  /// True between pause() and resume(): tracking makes no keyframe meanwhile.
  bool paused() const;
  /// Called with each keyframe once it is processed (on the mapping thread, no lock held):
  /// how loop closing gets its keyframes. Set before start().
  void set_keyframe_listener(std::function<void(KeyFrameId)> listener);

  /// Waits until mapping is idle and forgets its own state (the recent points): for a reset
  /// of the map by the tracker, which is the only thread that hands keyframes over.
  void reset();

  LocalMappingStats stats() const;

 private:
  void process(KeyFrameId kf);
  /// A new keyframe's words into the database: indexed for camera 0's, unindexed for its
  /// partner cameras' keyframes.
  void add_words(const KeyFrame& keyframe);
  void run();
  void notify_listener(KeyFrameId kf);

  Map& map_;
  const Rig& rig_;
  LocalMappingOptions options_;
  KeyframeDatabase* database_ = nullptr;
  std::vector<RecentPoint> recent_points_;
  uint64_t processed_ = 0;

  mutable std::mutex mutex_;  ///< guards the queue, the flags and stats_
  std::condition_variable changed_;
  std::deque<KeyFrameId> queue_;
  bool processing_ = false;
  bool stopping_ = false;
  bool paused_ = false;
  std::function<void(KeyFrameId)> listener_;
  std::exception_ptr error_;
  LocalMappingStats stats_;
  std::atomic<bool> stop_bundle_{false};
  std::thread thread_;
};

}  // namespace cubemap_slam
