#include "cubemap_slam/tracking/tracker.h"

#include "cubemap_slam/init/initial_map.h"

namespace cubemap_slam {
namespace {

void clear_matches(Frame& frame) { frame.points.assign(frame.points.size(), kNoMapPoint); }

/// The pose a fraction of the way from a to b (camera centres on the line, slerped rotation).
cubemap::Rigid3d interpolate(const cubemap::Rigid3d& a, const cubemap::Rigid3d& b, double f) {
  const cubemap::Rigid3d wa = a.inverse(), wb = b.inverse();
  const cubemap::Rigid3d world_from_cam(wa.rotation.slerp(f, wb.rotation),
                                        (1 - f) * wa.translation + f * wb.translation);
  return world_from_cam.inverse();
}

}  // namespace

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

Tracker::Tracker(Map& map, const Rig& rig, LocalMapper& mapper, const TrackingOptions& options)
    : map_(map),
      rig_(rig),
      mapper_(mapper),
      options_(options),
      initializer_(rig, options.initializer) {
  options_.pose.validate();
}

TrackedFrame Tracker::initialize(const Frame& input) {
  TrackedFrame result;
  result.index = input.index;
  result.timestamp = input.timestamp;
  std::optional<StreamInitialization> init = initializer_.add(input);
  if (!init) {
    result.note = initializer_.last_failure();
    return result;
  }
  const auto [kf1, kf2] = build_initial_map(
      map_, init->result, init->first.features, init->first.index, init->first.timestamp,
      init->second.features, init->second.index, init->second.timestamp);
  mapper_.enqueue(kf1);
  mapper_.enqueue(kf2);
  // The second keyframe as local mapping left it (synchronous mapping refines it at once).
  const KeyFrame second = map_.keyframe(kf2).value();
  Frame frame = input;
  frame.points = second.points;
  frame.cam_from_world = second.cam_from_world;
  state_ = TrackingState::kOk;
  reference_ = kf2;
  last_keyframe_index_ = frame.index;
  motion_.update(std::nullopt);
  motion_.update(frame.cam_from_world);
  last_frame_ = frame;
  result.state = state_;
  result.cam_from_world = frame.cam_from_world;
  result.tracked_points = frame.num_matched();
  result.reference = kf2;
  result.new_keyframe = kf2;

  TrackedFrame origin;
  origin.index = init->first.index;
  origin.timestamp = init->first.timestamp;
  origin.state = TrackingState::kOk;
  origin.cam_from_world = cubemap::Rigid3d();
  origin.tracked_points = map_.num_points_with_observations(kf1, 1);
  origin.reference = kf1;
  origin.new_keyframe = kf1;
  result.earlier.push_back(origin);
  const double span = init->second.timestamp - init->first.timestamp;
  const std::vector<MapPointId> initial_points = map_.points_of({kf1, kf2});
  for (const Frame& between : init->between) {
    const double f = span > 0 ? (between.timestamp - init->first.timestamp) / span : 0.5;
    result.earlier.push_back(track_against_initial_map(
        between, interpolate(cubemap::Rigid3d(), *frame.cam_from_world, f), initial_points, kf1));
  }
  return result;
}

TrackedFrame Tracker::track_against_initial_map(const Frame& input, const cubemap::Rigid3d& guess,
                                                const std::vector<MapPointId>& points,
                                                KeyFrameId reference) {
  TrackedFrame result;
  result.index = input.index;
  result.timestamp = input.timestamp;
  Frame frame = input;
  clear_matches(frame);
  frame.cam_from_world = guess;
  search_by_projection(frame, guess, map_, points, rig_, options_.motion_search);
  const PoseOptimizationResult r =
      optimize_frame_pose(frame, map_, rig_, options_.noise, options_.pose);
  if (!r.success || r.num_inliers < options_.min_local_map_inliers) {
    result.note = "not tracked against the initial map";
    return result;
  }
  const auto ref_pose = map_.keyframe_pose(reference);
  if (!ref_pose) return result;
  result.state = TrackingState::kOk;
  result.cam_from_world = frame.cam_from_world;
  result.tracked_points = frame.num_matched();
  result.reference = reference;
  result.cam_from_reference = *frame.cam_from_world * ref_pose->inverse();
  return result;
}

bool Tracker::track_with_motion_model(Frame& frame) {
  const auto predicted = motion_.predict();
  if (!predicted || !last_frame_) return false;
  frame.cam_from_world = predicted;
  const std::vector<MapPointId> candidates = linked_points(last_frame_->points);
  size_t found =
      search_by_projection(frame, *predicted, map_, candidates, rig_, options_.motion_search);
  if (found < options_.min_motion_matches) {
    clear_matches(frame);
    ProjectionSearchOptions wide = options_.motion_search;
    wide.radius_px *= 2.0;
    found = search_by_projection(frame, *predicted, map_, candidates, rig_, wide);
  }
  if (found < options_.min_motion_matches) return false;
  const PoseOptimizationResult r =
      optimize_frame_pose(frame, map_, rig_, options_.noise, options_.pose);
  return r.success && r.num_inliers >= options_.min_pose_inliers;
}

bool Tracker::track_reference_keyframe(Frame& frame, const cubemap::Rigid3d& guess) {
  if (!reference_) return false;
  const auto kf = map_.keyframe(*reference_);
  if (!kf) return false;
  clear_matches(frame);
  const size_t found = match_frame_to_keyframe(frame, *kf, options_.reference_match);
  if (found < options_.min_motion_matches) return false;
  frame.cam_from_world = guess;
  const PoseOptimizationResult r =
      optimize_frame_pose(frame, map_, rig_, options_.noise, options_.pose);
  return r.success && r.num_inliers >= options_.min_pose_inliers;
}

bool Tracker::track_local_map(Frame& frame) {
  const LocalMap local = build_local_map(map_, frame, reference_, options_.local_map);
  if (local.reference) reference_ = local.reference;
  std::vector<MapPointId> visible = linked_points(frame.points);
  search_by_projection(frame, *frame.cam_from_world, map_, local.points, rig_,
                       options_.local_search, &visible);
  const PoseOptimizationResult r =
      optimize_frame_pose(frame, map_, rig_, options_.noise, options_.pose);
  map_.add_tracking_counts(visible, linked_points(frame.points));
  return r.success && r.num_inliers >= options_.min_local_map_inliers;
}

void Tracker::decide_keyframe(const Frame& frame, TrackedFrame& result) {
  if (!reference_) return;
  KeyframeSituation s;
  s.tracked_points = frame.num_matched();
  const size_t min_observations = map_.num_keyframes() <= 2 ? 2 : 3;
  s.reference_points = map_.num_points_with_observations(*reference_, min_observations);
  s.frames_since_keyframe = frame.index - last_keyframe_index_;
  s.mapping_idle = mapper_.idle();
  if (!should_insert_keyframe(s, options_.keyframes)) return;
  const KeyFrameId kf = map_.add_keyframe_with_points(
      frame.index, frame.timestamp, *frame.cam_from_world, frame.features, frame.points);
  mapper_.enqueue(kf);
  reference_ = kf;
  last_keyframe_index_ = frame.index;
  result.new_keyframe = kf;
}

TrackedFrame Tracker::track(const Frame& input) {
  if (state_ == TrackingState::kNotInitialized) return initialize(input);
  TrackedFrame result;
  result.index = input.index;
  result.timestamp = input.timestamp;
  Frame frame = input;
  clear_matches(frame);
  bool ok = false;
  if (state_ == TrackingState::kOk && motion_.has_velocity()) ok = track_with_motion_model(frame);
  if (!ok && last_frame_) {
    ok = track_reference_keyframe(frame, *last_frame_->cam_from_world);
    if (!ok) result.note = "reference keyframe matching failed";
  }
  if (ok) {
    ok = track_local_map(frame);
    if (!ok) result.note = "too few inliers in the local map";
  }
  state_ = ok ? TrackingState::kOk : TrackingState::kLost;
  result.state = state_;
  if (!ok) {
    motion_.update(std::nullopt);
    return result;
  }
  result.note.clear();
  motion_.update(frame.cam_from_world);
  decide_keyframe(frame, result);
  result.cam_from_world = frame.cam_from_world;
  result.tracked_points = frame.num_matched();
  if (reference_) {
    if (const auto ref_pose = map_.keyframe_pose(*reference_)) {
      result.reference = reference_;
      result.cam_from_reference = *frame.cam_from_world * ref_pose->inverse();
    }
  }
  last_frame_ = std::move(frame);
  return result;
}

}  // namespace cubemap_slam
