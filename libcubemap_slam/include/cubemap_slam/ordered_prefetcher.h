#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

namespace cubemap_slam {

/// Produces items 0, 1, 2, ... of a sequence on a worker thread ahead of the consumer, at
/// most `depth` items ahead, and hands them out in order: the frame loop's pipeline (decode,
/// remap and features of frame k + 1 while frame k is tracked). `produce(i)` runs on the
/// worker, one item at a time in index order, so what it computes does not depend on timing;
/// it must not throw (fold an error into the item). Destroying the prefetcher stops the
/// worker after the item it is producing.
template <typename Item>
class OrderedPrefetcher {
 public:
  OrderedPrefetcher(size_t count, std::function<Item(size_t)> produce, size_t depth = 1)
      : count_(count), depth_(depth == 0 ? 1 : depth), produce_(std::move(produce)) {
    worker_ = std::thread([this] { run(); });
  }
  ~OrderedPrefetcher() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    changed_.notify_all();
    worker_.join();
  }
  OrderedPrefetcher(const OrderedPrefetcher&) = delete;
  OrderedPrefetcher& operator=(const OrderedPrefetcher&) = delete;

  /// The next item in order, waiting for it if needed; empty after the last.
  std::optional<Item> next() {
    std::unique_lock<std::mutex> lock(mutex_);
    if (handed_out_ == count_) return std::nullopt;
    changed_.wait(lock, [this] { return !ready_.empty(); });
    Item item = std::move(ready_.front());
    ready_.pop_front();
    ++handed_out_;
    lock.unlock();
    changed_.notify_all();
    return item;
  }

 private:
  void run() {
    for (size_t i = 0; i < count_; ++i) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [this] { return stopping_ || ready_.size() < depth_; });
        if (stopping_) return;
      }
      Item item = produce_(i);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        ready_.push_back(std::move(item));
      }
      changed_.notify_all();
    }
  }

  const size_t count_;
  const size_t depth_;
  std::function<Item(size_t)> produce_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Item> ready_;  ///< produced, not yet handed out (at most depth_)
  size_t handed_out_ = 0;
  bool stopping_ = false;
  std::thread worker_;  ///< last: starts after everything it uses
};

}  // namespace cubemap_slam
