#include "cubemap_slam/features/deferred_features.h"

#include <chrono>

namespace cubemap_slam {

const std::shared_ptr<const FrameFeatures>& DeferredFeatures::get() const {
  std::call_once(once_, [this] {
    const auto start = std::chrono::steady_clock::now();
    features_ = std::make_shared<const FrameFeatures>(compute_());
    seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    compute_ = nullptr;  // what it held (the image) is no longer needed
  });
  return features_;
}

bool DeferredFeatures::computed() const { return features_ != nullptr; }

double DeferredFeatures::seconds() const { return seconds_; }

}  // namespace cubemap_slam
