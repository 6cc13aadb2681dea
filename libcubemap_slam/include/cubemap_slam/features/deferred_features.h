#pragma once

#include <functional>
#include <memory>
#include <mutex>

#include "cubemap_slam/features/orb_extractor.h"

namespace cubemap_slam {

/// A frame's features described the first time someone asks for them, at most once: a
/// stereo partner's frame costs its remap and ORB only on the frames tracking uses it for
/// (a new map, a keyframe). Thread-safe: concurrent get() calls wait for one computation.
class DeferredFeatures {
 public:
  using Compute = std::function<FrameFeatures()>;

  explicit DeferredFeatures(Compute compute) : compute_(std::move(compute)) {}

  /// The features, computed on the first call. A computation that throws is retried by the
  /// next call.
  const std::shared_ptr<const FrameFeatures>& get() const;

  /// Whether get() has computed them, and the seconds it took (0 before). For the thread
  /// that called get(), or one synchronized with it.
  bool computed() const;
  double seconds() const;

 private:
  mutable std::once_flag once_;
  mutable Compute compute_;
  mutable std::shared_ptr<const FrameFeatures> features_;
  mutable double seconds_ = 0.0;
};

}  // namespace cubemap_slam
