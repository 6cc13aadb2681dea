#include "cubemap_slam/map/map_update_gate.h"

namespace cubemap_slam {

void MapUpdateGate::lock() {
  std::unique_lock<std::mutex> lock(mutex_);
  ++writers_waiting_;
  changed_.wait(lock, [&] { return !writing_ && readers_ == 0; });
  --writers_waiting_;
  writing_ = true;
}

bool MapUpdateGate::try_lock() {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (writing_ || readers_ > 0) return false;
  writing_ = true;
  return true;
}

void MapUpdateGate::unlock() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    writing_ = false;
  }
  changed_.notify_all();
}

void MapUpdateGate::lock_shared() {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait(lock, [&] { return !writing_ && writers_waiting_ == 0; });
  ++readers_;
}

bool MapUpdateGate::try_lock_shared() {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (writing_ || writers_waiting_ > 0) return false;
  ++readers_;
  return true;
}

void MapUpdateGate::unlock_shared() {
  bool last = false;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    last = --readers_ == 0;
  }
  if (last) changed_.notify_all();
}

}  // namespace cubemap_slam
