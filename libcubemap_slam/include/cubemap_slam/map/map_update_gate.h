#pragma once

#include <condition_variable>
#include <mutex>

namespace cubemap_slam {

/// A shared/exclusive lock that puts writers first (a SharedMutex for std::shared_lock and
/// std::unique_lock): tracking holds it shared while it tracks one frame, the units that move
/// many poses and points at once (loop correction, global BA's merge, local BA's write-back)
/// hold it exclusively, so a frame is tracked before or after such a move, never across one.
/// A writer waiting keeps new readers out: a tracking loop that takes it again at once does
/// not starve a correction.
class MapUpdateGate {
 public:
  void lock();
  bool try_lock();
  void unlock();
  void lock_shared();
  /// False while a writer holds the gate or waits for it.
  bool try_lock_shared();
  void unlock_shared();

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  int readers_ = 0;
  int writers_waiting_ = 0;
  bool writing_ = false;
};

}  // namespace cubemap_slam
