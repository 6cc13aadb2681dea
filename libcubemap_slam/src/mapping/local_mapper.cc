#include "cubemap_slam/mapping/local_mapper.h"

#include <algorithm>
#include <chrono>
#include <set>

#include "cubemap_slam/lap_timer.h"

namespace cubemap_slam {

LocalMapper::LocalMapper(Map& map, const Rig& rig, const LocalMappingOptions& options,
                         KeyframeDatabase* database)
    : map_(map), rig_(rig), options_(options), database_(database) {
  options_.bundle.stop = &stop_bundle_;
}

LocalMapper::~LocalMapper() {
  try {
    finish();
  } catch (...) {
    // An error of the thread was not collected by finish(); nothing to report it to here.
  }
}

void LocalMapper::start() {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (thread_.joinable()) return;
  stopping_ = false;
  thread_ = std::thread([this] { run(); });
}

void LocalMapper::enqueue(KeyFrameId kf) {
  if (!thread_.joinable()) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      processing_ = true;
    }
    process(kf);
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      processing_ = false;
    }
    notify_listener(kf);
    return;
  }
  std::unique_lock<std::mutex> lock(mutex_);
  if (queue_.size() >= options_.queue_capacity) stop_bundle_ = true;
  changed_.wait(lock, [&] { return queue_.size() < options_.queue_capacity || error_; });
  if (error_) std::rethrow_exception(error_);
  queue_.push_back(kf);
  changed_.notify_all();
}

bool LocalMapper::idle() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return queue_.empty() && !processing_;
}

void LocalMapper::finish() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    changed_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
  const std::lock_guard<std::mutex> lock(mutex_);
  if (error_) {
    const std::exception_ptr error = error_;
    error_ = nullptr;
    std::rethrow_exception(error);
  }
}

void LocalMapper::interrupt_bundle() {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (processing_) stop_bundle_ = true;
}

void LocalMapper::wait_until_accepting() {
  std::unique_lock<std::mutex> lock(mutex_);
  if (!thread_.joinable()) return;
  changed_.wait(lock, [&] {
    return (queue_.empty() && !processing_ && !paused_) || stopping_ || error_;
  });
  if (error_) std::rethrow_exception(error_);
}

void LocalMapper::reset() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return (queue_.empty() && !processing_) || error_; });
  if (error_) std::rethrow_exception(error_);
  recent_points_.clear();
}

void LocalMapper::pause() {
  std::unique_lock<std::mutex> lock(mutex_);
  paused_ = true;
  stop_bundle_ = true;
  changed_.wait(lock, [&] { return !processing_ || error_; });
}

void LocalMapper::resume() {
  const std::lock_guard<std::mutex> lock(mutex_);
  paused_ = false;
  stop_bundle_ = false;
  changed_.notify_all();
}

bool LocalMapper::paused() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return paused_;
}

void LocalMapper::set_keyframe_listener(std::function<void(KeyFrameId)> listener) {
  const std::lock_guard<std::mutex> lock(mutex_);
  listener_ = std::move(listener);
}

LocalMappingStats LocalMapper::stats() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

void LocalMapper::run() {
  for (;;) {
    KeyFrameId kf;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock,
                    [&] { return (!queue_.empty() && !paused_) || (stopping_ && queue_.empty()); });
      if (queue_.empty()) return;  // stopping, and everything is processed
      kf = queue_.front();
      queue_.pop_front();
      processing_ = true;
      stop_bundle_ = false;
      changed_.notify_all();
    }
    try {
      process(kf);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex_);
      error_ = std::current_exception();
      processing_ = false;
      queue_.clear();
      changed_.notify_all();
      return;
    }
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      processing_ = false;
      changed_.notify_all();
    }
    notify_listener(kf);
  }
}

void LocalMapper::notify_listener(KeyFrameId kf) {
  std::function<void(KeyFrameId)> listener;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    listener = listener_;
  }
  if (listener && map_.has_keyframe(kf)) listener(kf);
}

void LocalMapper::add_words(const KeyFrame& keyframe) {
  // Place recognition holds the tracked camera's keyframes; a rig's partner keyframes keep
  // their words for guided matching only, computed once here.
  const Vocabulary& vocabulary = database_->vocabulary();
  if (keyframe.features && keyframe.camera == 0)
    database_->add_keyframe(keyframe.id, *keyframe.features);
  else if (keyframe.features && !database_->words(keyframe.id))
    database_->add_unindexed(words_of(vocabulary, *keyframe.features, keyframe.id));
  for (KeyFrameId p : keyframe.rig_partners)
    if (const auto partner = map_.keyframe(p); partner && partner->features && !database_->words(p))
      database_->add_unindexed(words_of(vocabulary, *partner->features, p));
}

void LocalMapper::process(KeyFrameId kf) {
  const auto start = std::chrono::steady_clock::now();
  const double cpu_start = thread_cpu_seconds();
  auto mark = start;
  LocalMappingStats done;
  {
    const auto keyframe = map_.keyframe(kf);
    if (!keyframe) return;  // removed before its turn
    if (database_) add_words(*keyframe);
  }
  done.database_seconds = lap_seconds(mark);
  map_.update_connections(kf);
  done.points_culled = cull_recent_points(map_, recent_points_, processed_, options_.point_culling);
  done.culling_seconds += lap_seconds(mark);

  // New points with the best covisible keyframes.
  const std::vector<KeyFrameId> neighbours =
      map_.best_covisible(kf, options_.triangulation_neighbours);
  for (MapPointId p : create_map_points(map_, rig_, kf, neighbours, options_.noise,
                                        options_.creation, database_)) {
    recent_points_.push_back({p, processed_});
    ++done.points_created;
  }
  done.creation_seconds = lap_seconds(mark);

  // Fusion with the neighbours and their best neighbours.
  std::set<KeyFrameId> targets;
  for (KeyFrameId n : map_.best_covisible(kf, options_.fusion_neighbours)) {
    targets.insert(n);
    for (KeyFrameId second : map_.best_covisible(n, 5))
      if (second != kf) targets.insert(second);
  }
  const std::vector<KeyFrameId> fusion_targets(targets.begin(), targets.end());
  done.fused =
      fuse_with_neighbours(map_, rig_, kf, fusion_targets, options_.noise, options_.fusion);
  map_.update_connections(kf);
  for (KeyFrameId n : fusion_targets)
    if (map_.keyframe(n)) map_.update_connections(n);
  done.fusion_seconds = lap_seconds(mark);

  // Local BA: the keyframe and its best covisible ones move; the other observers of their
  // points hold (those sharing most of them, up to max_fixed_keyframes), and so does the
  // first keyframe (the gauge).
  std::vector<KeyFrameId> free = map_.best_covisible(kf, options_.bundle_neighbours);
  free.push_back(kf);
  std::vector<KeyFrameId> fixed =
      map_.observers_of(map_.points_of(free), free, options_.max_fixed_keyframes);
  if (const auto first = std::find(free.begin(), free.end(), KeyFrameId{0}); first != free.end()) {
    free.erase(first);
    fixed.push_back(0);
  }
  if (fixed.empty() && free.size() > 1) {
    const auto oldest = std::min_element(free.begin(), free.end());
    fixed.push_back(*oldest);
    free.erase(oldest);
  }
  if (!free.empty() && !fixed.empty()) {
    const BundleResult ba =
        bundle_adjust_map(map_, rig_, free, fixed, options_.noise, options_.bundle);
    done.bundle_adjustments = ba.success ? 1 : 0;
    std::vector<KeyFrameId> involved = free;
    involved.insert(involved.end(), fixed.begin(), fixed.end());
    done.outlier_observations = remove_outlier_observations(
        map_, rig_, involved, options_.bundle.metric, options_.noise, options_.bundle.huber_chi2);
  }
  done.bundle_seconds = lap_seconds(mark);

  if (options_.cull_keyframes) {
    // Older keyframes only: newer ones may still wait in the queue.
    std::vector<KeyFrameId> candidates;
    for (KeyFrameId n : map_.best_covisible(kf, 1000))
      if (n < kf) candidates.push_back(n);
    const std::vector<KeyFrameId> culled =
        cull_redundant_keyframes(map_, candidates, options_.keyframe_culling);
    done.keyframes_culled = culled.size();
    if (database_)
      for (KeyFrameId c : culled) database_->erase(c);
  }
  done.culling_seconds += lap_seconds(mark);
  ++processed_;
  done.keyframes = 1;
  done.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = thread_cpu_seconds() - cpu_start;

  const std::lock_guard<std::mutex> lock(mutex_);
  stats_.keyframes += done.keyframes;
  stats_.points_created += done.points_created;
  stats_.points_culled += done.points_culled;
  stats_.fused += done.fused;
  stats_.outlier_observations += done.outlier_observations;
  stats_.keyframes_culled += done.keyframes_culled;
  stats_.bundle_adjustments += done.bundle_adjustments;
  stats_.seconds += done.seconds;
  stats_.keyframe_seconds.push_back(done.seconds);
  stats_.keyframe_cpu_seconds.push_back(cpu);
  stats_.creation_seconds += done.creation_seconds;
  stats_.fusion_seconds += done.fusion_seconds;
  stats_.bundle_seconds += done.bundle_seconds;
  stats_.culling_seconds += done.culling_seconds;
  stats_.database_seconds += done.database_seconds;
}

}  // namespace cubemap_slam
