#include "cubemap_slam/tracking/recovery_confirmation.h"

namespace cubemap_slam {
namespace {

/// What is reported of a frame whose recovery is not confirmed yet: no pose.
TrackedFrame held_back(const TrackedFrame& frame) {
  TrackedFrame held;
  held.index = frame.index;
  held.timestamp = frame.timestamp;
  held.state = TrackingState::kLost;
  held.note = "recovery to be confirmed";
  return held;
}

}  // namespace

size_t RecoveryConfirmation::frames_needed(TrackingEvent event) const {
  return event == TrackingEvent::kRecovered ? options_.blackout_frames : options_.recovery_frames;
}

TrackedFrame RecoveryConfirmation::pass(TrackedFrame frame, bool recovered) {
  if (recovered && frames_needed(frame.event) > 0) {
    pending_ = Pending{frame.event, frame.relocalization, {frame}};
    return held_back(frame);
  }
  if (!pending_) return frame;
  pending_->frames.push_back(frame);
  if (pending_->frames.size() <= frames_needed(pending_->event)) return held_back(frame);
  // Confirmed: this frame reports the recovery and the frames held back since.
  frame.event = pending_->event;
  frame.relocalization = pending_->relocalization;
  pending_->frames.pop_back();
  frame.earlier = std::move(pending_->frames);
  pending_.reset();
  return frame;
}

}  // namespace cubemap_slam
