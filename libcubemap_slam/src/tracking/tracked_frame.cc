#include "cubemap_slam/tracking/tracked_frame.h"

namespace cubemap_slam {

std::string_view state_name(TrackingState state) {
  switch (state) {
    case TrackingState::kNotInitialized:
      return "not-initialized";
    case TrackingState::kOk:
      return "ok";
    case TrackingState::kLost:
      return "lost";
  }
  return "unknown";
}

std::string_view event_name(TrackingEvent event) {
  switch (event) {
    case TrackingEvent::kNone:
      return "none";
    case TrackingEvent::kLost:
      return "lost";
    case TrackingEvent::kRelocalized:
      return "relocalized";
    case TrackingEvent::kRecovered:
      return "recovered";
    case TrackingEvent::kReset:
      return "reset";
    case TrackingEvent::kUninformative:
      return "uninformative";
    case TrackingEvent::kNewMap:
      return "new-map";
  }
  return "unknown";
}

}  // namespace cubemap_slam
