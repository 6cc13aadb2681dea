#include "cubemap_slam/tracking/keyframe_decision.h"

namespace cubemap_slam {

bool should_insert_keyframe(const KeyframeSituation& s, const KeyframeDecisionOptions& o) {
  if (s.tracked_points < o.min_tracked) return false;
  const bool long_since = s.frames_since_keyframe >= o.max_frames;                      // c1a
  const bool idle_and_due = s.mapping_idle && s.frames_since_keyframe >= o.min_frames;  // c1b
  const bool few_tracked = s.tracked_points < o.tracked_ratio * s.reference_points;     // c2
  return (long_since || idle_and_due) && few_tracked;
}

bool should_interrupt_mapping(const KeyframeSituation& s, const KeyframeDecisionOptions& o) {
  return !s.mapping_idle && s.tracked_points < o.interrupt_ratio * s.reference_points;
}

}  // namespace cubemap_slam
