#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cubemap_slam/init/two_view_initializer.h"
#include "cubemap_slam/map/frame.h"

namespace cubemap_slam {

struct StreamInitializerOptions {
  size_t min_keypoints = 100;   ///< a frame with fewer cannot start an initialization
  uint64_t max_frame_gap = 30;  ///< the first frame is replaced after this many failures
  uint64_t min_frame_gap = 1;   ///< frames between the first frame and the first attempt
  InitializerOptions two_view;
};

/// A successful initialization and the two frames it joins.
struct StreamInitialization {
  TwoViewInitialization result;
  Frame first, second;
  std::vector<Frame> between;  ///< the frames offered between the two, in order
};

/// Initialization driven by the stream (ORB-SLAM's monocular initializer): the first usable
/// frame is kept, and each following frame is tried against it; the first frame is replaced
/// when too few matches survive (the view changed too much) or after max_frame_gap frames.
class StreamInitializer {
 public:
  explicit StreamInitializer(const Rig& rig, const StreamInitializerOptions& options = {});
  /// Offers the next frame; returns the initialization once one succeeds.
  std::optional<StreamInitialization> add(const Frame& frame);
  /// Why the last attempt failed (empty before any attempt).
  const std::string& last_failure() const { return last_failure_; }
  void reset() {
    first_.reset();
    between_.clear();
  }

 private:
  const Rig& rig_;
  StreamInitializerOptions options_;
  std::optional<Frame> first_;
  std::vector<Frame> between_;
  std::string last_failure_;
};

}  // namespace cubemap_slam
