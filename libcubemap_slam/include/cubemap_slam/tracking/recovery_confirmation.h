#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "cubemap_slam/tracking/tracked_frame.h"

namespace cubemap_slam {

struct RecoveryConfirmationOptions {
  /// A recovery (relocalization or the motion model across a blackout) is reported only once
  /// this many following frames tracked too; until then its frames are held back (state
  /// lost), and dropped if tracking fails in between.
  size_t recovery_frames = 5;
  /// The same for the motion model across a blackout: the motion itself is evidence.
  size_t blackout_frames = 2;
};

/// The frames of a recovery held back until it is confirmed: repeated structure can verify
/// a wrong place on one frame, but the wrong place does not hold as the camera moves on.
class RecoveryConfirmation {
 public:
  explicit RecoveryConfirmation(const RecoveryConfirmationOptions& options = {})
      : options_(options) {}

  /// A tracked frame passes: a recovery (`recovered`, its event in the frame) starts being
  /// held; while one is, the frame is held too. Returns what to report: a frame held back
  /// (state lost, no pose), or once the recovery is confirmed the frame with the recovery's
  /// event and the frames held back before it in `earlier`; any other frame as it is.
  TrackedFrame pass(TrackedFrame frame, bool recovered);
  /// Whether a recovery waits for its confirmation.
  bool pending() const { return pending_.has_value(); }
  /// Drops a recovery not yet confirmed (tracking failed in between) and its frames.
  void cancel() { pending_.reset(); }

 private:
  size_t frames_needed(TrackingEvent event) const;
  struct Pending {
    TrackingEvent event = TrackingEvent::kNone;
    std::optional<RelocalizationResult> relocalization;
    std::vector<TrackedFrame> frames;
  };
  RecoveryConfirmationOptions options_;
  std::optional<Pending> pending_;
};

}  // namespace cubemap_slam
