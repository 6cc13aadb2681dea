#include "cubemap_slam/tracking/frame_tracking.h"

#include <algorithm>
#include <cmath>

namespace cubemap_slam {
namespace {

/// The frame's descriptors of the points it tracked: in a fast turn a point's keyframes saw it
/// from too far round for its own descriptor to match, and the last frame saw it as the next
/// one does (FrameTrackingOptions::seen_search_below).
SeenDescriptors seen_descriptors(const Frame& frame) {
  SeenDescriptors seen;
  if (!frame.features) return seen;
  for (size_t i = 0; i < frame.points.size(); ++i)
    if (frame.points[i] != kNoMapPoint)
      seen.emplace(frame.points[i], frame.features->descriptor(i));
  return seen;
}

bool pose_holds(Frame& frame, const Map& map, const Rig& rig, const FrameTrackingOptions& o,
                size_t min_inliers, const std::vector<cubemap::Rigid3d>& partner_from_cam = {}) {
  const PoseOptimizationResult r =
      optimize_frame_pose(frame, map, rig, o.noise, o.pose, partner_from_cam);
  return r.success && r.num_inliers >= min_inliers;
}

}  // namespace

void clear_matches(Frame& frame) {
  frame.points.assign(frame.points.size(), kNoMapPoint);
  frame.partner_points.clear();
}

bool track_with_motion_model(Frame& frame, const MotionModel& motion, const Frame& last,
                             std::optional<KeyFrameId> reference, const Map& map, const Rig& rig,
                             const FrameTrackingOptions& options, bool across_blackout) {
  const auto predicted = motion.predict(frame.timestamp);
  if (!predicted) return false;
  frame.cam_from_world = predicted;
  std::vector<MapPointId> candidates = linked_points(last.points);
  if (across_blackout && reference) {
    // The camera may have gone far: the last frame's points and those of the reference
    // keyframe's neighbourhood.
    std::vector<KeyFrameId> around = map.best_covisible(*reference, 20);
    around.push_back(*reference);
    candidates = map.points_of(around);
  }
  // A prediction over several frame intervals is less sure: a wider window from the start.
  ProjectionSearchOptions search = options.motion_search;
  const double intervals = motion.intervals_until(frame.timestamp);
  if (intervals > 1.5) search.radius_px *= std::min(4.0, std::sqrt(intervals));
  // By the points' own descriptors; where they find too few, by the last frame's view too,
  // when that frame is the one before (after a gap or a blackout its view is not this one's).
  // The last frame's descriptors are gathered only when a search falls short (most frames
  // never need them).
  const bool consecutive = !across_blackout && intervals <= 1.5;
  std::optional<SeenDescriptors> seen;
  const auto search_with = [&](const ProjectionSearchOptions& o) {
    size_t n = search_by_projection(frame, *predicted, map, candidates, rig, o);
    if (consecutive && n < options.seen_search_below * static_cast<double>(candidates.size())) {
      if (!seen) seen = seen_descriptors(last);
      n += search_by_projection(frame, *predicted, map, candidates, rig, o, nullptr, &*seen);
    }
    return n;
  };
  size_t found = search_with(search);
  if (found < options.min_motion_matches) {
    clear_matches(frame);
    ProjectionSearchOptions wide = search;
    wide.radius_px *= 2.0;
    found = search_with(wide);
  }
  if (found < options.min_motion_matches) return false;
  return pose_holds(frame, map, rig, options, options.min_pose_inliers);
}

bool track_from_last_pose(Frame& frame, const Frame& last, const Map& map, const Rig& rig,
                          const FrameTrackingOptions& options) {
  if (!last.cam_from_world) return false;
  frame.cam_from_world = last.cam_from_world;
  ProjectionSearchOptions wide = options.motion_search;
  wide.radius_px *= 2.0;
  const size_t found =
      search_by_projection(frame, *last.cam_from_world, map, linked_points(last.points), rig, wide);
  if (found >= options.min_motion_matches &&
      pose_holds(frame, map, rig, options, options.min_pose_inliers))
    return true;
  clear_matches(frame);
  return false;
}

bool track_reference_keyframe(Frame& frame, const KeyFrame& reference,
                              const cubemap::Rigid3d& guess, const Map& map, const Rig& rig,
                              const FrameTrackingOptions& options) {
  clear_matches(frame);
  const size_t found = match_frame_to_keyframe(frame, reference, options.reference_match);
  if (found < options.min_motion_matches) return false;
  frame.cam_from_world = guess;
  return pose_holds(frame, map, rig, options, options.min_pose_inliers);
}

bool track_against_initial_map(Frame& frame, const cubemap::Rigid3d& guess,
                               const std::vector<MapPointId>& points, const Map& map,
                               const Rig& rig, const FrameTrackingOptions& options,
                               const std::vector<cubemap::Rigid3d>& partner_from_cam) {
  clear_matches(frame);
  frame.cam_from_world = guess;
  search_by_projection(frame, guess, map, points, rig, options.motion_search);
  search_partners_by_projection(frame, partner_from_cam, map, points, rig, options.motion_search);
  return pose_holds(frame, map, rig, options, options.min_local_map_inliers, partner_from_cam);
}

}  // namespace cubemap_slam
