#include "cubemap_slam/init/stream_initializer.h"

namespace cubemap_slam {

StreamInitializer::StreamInitializer(const Rig& rig, const StreamInitializerOptions& options)
    : rig_(rig), options_(options) {
  options_.two_view.validate();
}

std::optional<StreamInitialization> StreamInitializer::add(const Frame& frame) {
  if (!frame.features || frame.features->size() < options_.min_keypoints) {
    last_failure_ = "too few keypoints in frame " + std::to_string(frame.index);
    reset();
    return std::nullopt;
  }
  if (!first_) {
    first_ = frame;
    return std::nullopt;
  }
  const uint64_t gap = frame.index - first_->index;
  if (gap < options_.min_frame_gap) {
    between_.push_back(frame);
    return std::nullopt;
  }
  TwoViewInitialization init =
      initialize_two_view(rig_, *first_->features, *frame.features, options_.two_view);
  if (init.success) {
    StreamInitialization done{std::move(init), *first_, frame, std::move(between_)};
    reset();
    last_failure_.clear();
    return done;
  }
  last_failure_ = init.reason;
  if (init.candidate_matches < options_.two_view.min_matches || gap >= options_.max_frame_gap) {
    reset();
    first_ = frame;
  } else {
    between_.push_back(frame);
  }
  return std::nullopt;
}

}  // namespace cubemap_slam
