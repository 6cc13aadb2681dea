#include "cubemap_slam/loop/loop_closer.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "cubemap_slam/lap_timer.h"

namespace cubemap_slam {
namespace {

/// Pauses local mapping for its lifetime.
class MappingPause {
 public:
  explicit MappingPause(LocalMapper& mapper)
      : mapper_(mapper), start_(std::chrono::steady_clock::now()) {
    mapper_.pause();
  }
  ~MappingPause() { mapper_.resume(); }
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  LocalMapper& mapper_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

LoopCloser::LoopCloser(Map& map, const Rig& rig, const KeyframeDatabase& database,
                       LocalMapper& mapper, const LoopClosingOptions& options)
    : map_(map),
      rig_(rig),
      database_(database),
      mapper_(mapper),
      options_(options),
      detector_(map, database, options.detection),
      epoch_(map.epoch()) {
  options_.global_bundle.stop = &stop_global_bundle_;
  options_.global_bundle.validate();
}

LoopCloser::~LoopCloser() {
  try {
    finish();
  } catch (...) {
    // An error of the threads was not collected by finish(); nothing to report it to here.
  }
}

void LoopCloser::start() {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (thread_.joinable()) return;
  stopping_ = false;
  thread_ = std::thread([this] { run(); });
}

void LoopCloser::enqueue(KeyFrameId kf) {
  if (!options_.enabled) return;
  if (!thread_.joinable()) {
    process(kf);
    return;
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  if (error_) return;  // reported by finish()
  queue_.push_back(kf);
  changed_.notify_all();
}

void LoopCloser::finish() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    changed_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
  if (global_bundle_.joinable()) global_bundle_.join();
  const std::lock_guard<std::mutex> lock(mutex_);
  if (error_) {
    const std::exception_ptr error = error_;
    error_ = nullptr;
    std::rethrow_exception(error);
  }
}

LoopClosingStats LoopCloser::stats() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void LoopCloser::run() {
  for (;;) {
    KeyFrameId kf;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [&] { return !queue_.empty() || stopping_; });
      if (queue_.empty()) return;
      kf = queue_.front();
      queue_.pop_front();
    }
    try {
      process(kf);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
      queue_.clear();
      return;
    }
  }
}

void LoopCloser::process(KeyFrameId kf) {
  const uint64_t epoch = map_.epoch();
  if (epoch != epoch_) {  // the map was reset: its loops are gone
    epoch_ = epoch;
    detector_.reset();
    last_loop_.reset();
  }
  auto mark = std::chrono::steady_clock::now();
  const uint64_t corrections = map_.corrections();
  const LoopDetection detection = detector_.detect(kf, last_loop_);
  const double detection_s = lap_seconds(mark);
  if (options_.merge_maps && !detection.merge_candidates.empty()) {
    // A place of another map: merging comes first (ORB-SLAM3's order).
    LoopMatchAttempt across = match_loop(map_, database_, rig_, kf, detection.merge_candidates,
                                         options_.correction.noise, options_.matching, kf);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      ++stats_.merges_detected;
      for (const auto& [reason, n] : across.rejections) stats_.merge_rejections[reason] += n;
    }
    if (across.match) {
      // A look-alike place verifies as well as the true one: where the camera could not have
      // gone between the maps, it is not the place.
      const MergeReach reach =
          check_merge_reach(map_, *across.match, first_of_run_.load(), options_.merge_reach);
      if (!reach.within) {
        const std::lock_guard<std::mutex> lock(mutex_);
        ++stats_.merge_rejections["beyond the camera's reach"];
        across.match.reset();
      }
    }
    if (across.match && merge(*across.match, epoch, corrections)) return;
  }
  LoopMatchAttempt attempt;
  if (!detection.candidates.empty()) {
    attempt = match_loop(map_, database_, rig_, kf, detection.candidates, options_.correction.noise,
                         options_.matching, kf);
  }
  const double sim3_s = lap_seconds(mark);
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.keyframes;
    stats_.detection_seconds += detection_s;
    stats_.sim3_seconds += sim3_s;
    if (!detection.candidates.empty()) {
      ++stats_.detected;
      if (!attempt.match) ++stats_.rejected;
      for (const auto& [reason, n] : attempt.rejections) stats_.rejections[reason] += n;
    }
  }
  if (attempt.match) close_loop(*attempt.match, epoch, corrections);
}

bool LoopCloser::merge(LoopMatch match, uint64_t epoch, uint64_t corrections) {
  stop_global_bundle();  // its snapshot predates the merge
  MapMergeStats merged;
  double pause_s = 0.0;
  {
    MappingPause pause(mapper_);
    if (map_.corrections() != corrections) {
      // A correction moved one of the maps since the match was verified: verify it again.
      std::optional<LoopMatch> again = verify_again(match);
      if (!again) {
        const std::lock_guard<std::mutex> lock(mutex_);
        ++stats_.merge_rejections["stale after a correction"];
        return false;
      }
      match = std::move(*again);
    }
    {
      const auto update = map_.hold_for_update();  // tracking waits for the whole move
      if (map_.epoch() != epoch) return false;
      merged = merge_maps(map_, rig_, match, options_.merging);
    }
    // The seam welded with tracking going on (mapping still paused).
    weld_merged_maps(map_, rig_, merged, options_.merging);
    pause_s = pause.seconds();
  }
  if (!merged.applied) {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.merge_rejections["gone"];
    return false;
  }
  detector_.reset();
  last_loop_ = match.keyframe;
  MergedMaps event;
  if (const auto kf = map_.keyframe(match.keyframe)) event.frame_index = kf->frame_index;
  if (const auto kf = map_.keyframe(match.loop_keyframe)) event.other_frame_index = kf->frame_index;
  event.moved = merged.moved;
  event.into = merged.into;
  event.moved_keyframes = merged.moved_keyframes;
  event.inliers = match.inliers;
  event.fused = merged.fused;
  event.scale = match.corrected_cam_from_world.scale;
  event.rigid = match.rigid;
  event.seconds = merged.seconds;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stats_.merges.push_back(event);
    stats_.longest_mapping_pause_seconds = std::max(stats_.longest_mapping_pause_seconds, pause_s);
  }
  start_global_bundle(epoch, merged.into);
  return true;
}

std::optional<LoopMatch> LoopCloser::verify_again(const LoopMatch& match) const {
  return match_loop(map_, database_, rig_, match.keyframe, {match.loop_keyframe},
                    options_.correction.noise, options_.matching, match.keyframe)
      .match;
}

void LoopCloser::close_loop(LoopMatch loop, uint64_t epoch, uint64_t corrections) {
  stop_global_bundle();  // its snapshot predates this loop
  LoopCorrectionStats correction;
  double pause_s = 0.0;
  {
    MappingPause pause(mapper_);
    std::optional<PendingLoopGraph> pending;
    {
      // Tracking waits while the loop's neighbourhood moves and fuses, so that it never
      // tracks in a half-moved neighbourhood.
      const auto update = map_.hold_for_update();
      if (map_.epoch() != epoch) return;
      if (map_.corrections() != corrections) {
        // A global BA was merged since the loop was verified: its Sim(3) is stale.
        std::optional<LoopMatch> again = verify_again(loop);
        if (!again) {
          const std::lock_guard<std::mutex> lock(mutex_);
          ++stats_.rejected;
          ++stats_.rejections["stale after global BA"];
          return;
        }
        loop = std::move(*again);
      }
      pending = correct_loop_group(map_, rig_, loop, options_.correction, &correction);
    }
    // The essential graph is optimised with tracking going on in the corrected
    // neighbourhood (mapping still paused); what tracking adds meanwhile follows the
    // correction through its keyframes.
    if (pending) {
      const std::optional<MapCorrection> spread =
          spread_loop_correction(*pending, options_.correction, &correction);
      const auto update = map_.hold_for_update();
      if (spread && map_.epoch() == epoch) map_.apply_correction(*spread);
    }
    pause_s = pause.seconds();
  }
  if (!correction.applied) {
    // Mapping culled one of the two keyframes between the verification and the pause.
    const std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.rejected;
    ++stats_.rejections["gone"];
    return;
  }
  detector_.reset();
  last_loop_ = loop.keyframe;
  ClosedLoop closed;
  closed.keyframe = loop.keyframe;
  closed.loop_keyframe = loop.loop_keyframe;
  closed.inliers = loop.inliers;
  closed.scale = loop.corrected_cam_from_world.scale;
  closed.rigid = loop.rigid;
  closed.neighbour_matches = loop.neighbour_matches;
  closed.keyframe_from_loop_keyframe = loop.keyframe_from_loop_keyframe;
  if (const auto kf = map_.keyframe(loop.keyframe)) closed.frame_index = kf->frame_index;
  if (const auto kf = map_.keyframe(loop.loop_keyframe)) closed.loop_frame_index = kf->frame_index;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    ++stats_.accepted;
    stats_.loops.push_back(closed);
    stats_.correction_seconds += correction.correction_seconds;
    stats_.essential_graph_seconds += correction.graph_seconds;
    stats_.longest_mapping_pause_seconds = std::max(stats_.longest_mapping_pause_seconds, pause_s);
  }
  if (const std::optional<MapId> loop_map = map_.map_of(loop.keyframe))
    start_global_bundle(epoch, *loop_map);
}

void LoopCloser::start_global_bundle(uint64_t epoch, MapId which) {
  if (!options_.global_bundle_adjustment) return;
  if (thread_.joinable())
    global_bundle_ = std::thread([this, epoch, which] { run_global_bundle(epoch, which); });
  else
    run_global_bundle(epoch, which);
}

void LoopCloser::stop_global_bundle() {
  if (!global_bundle_.joinable()) return;
  stop_global_bundle_ = true;
  global_bundle_.join();
  stop_global_bundle_ = false;
}

void LoopCloser::run_global_bundle(uint64_t epoch, MapId which) {
  try {
    auto mark = std::chrono::steady_clock::now();
    BundleResult result;
    const MapCorrection correction = global_bundle_adjustment(
        map_, which, rig_, options_.correction.noise, options_.global_bundle, &result);
    const bool stopped = stop_global_bundle_;
    bool merged = false;
    double pause_s = 0.0;
    if (result.success && !stopped) {
      MappingPause pause(mapper_);
      const auto update = map_.hold_for_update();
      if (map_.epoch() == epoch) {
        map_.apply_correction(correction);
        merged = true;
      }
      pause_s = pause.seconds();
    }
    const std::lock_guard<std::mutex> lock(mutex_);
    stats_.global_bundle_seconds += lap_seconds(mark);
    stats_.global_bundle_adjustments += merged;
    stats_.global_bundle_adjustments_stopped += stopped;
    if (result.success && std::abs(std::log(result.scale_change)) >
                              std::abs(std::log(stats_.global_bundle_scale_change))) {
      stats_.global_bundle_scale_change = result.scale_change;
    }
    stats_.longest_mapping_pause_seconds = std::max(stats_.longest_mapping_pause_seconds, pause_s);
  } catch (...) {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!error_) error_ = std::current_exception();
  }
}

}  // namespace cubemap_slam
