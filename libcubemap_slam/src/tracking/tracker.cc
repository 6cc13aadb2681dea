#include "cubemap_slam/tracking/tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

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

/// The frame's descriptors of the points it tracked: in a fast turn a point's keyframes saw it
/// from too far round for its own descriptor to match, and the last frame saw it as the next
/// one does (TrackingOptions::seen_search_below).
SeenDescriptors seen_descriptors(const Frame& frame) {
  SeenDescriptors seen;
  if (!frame.features) return seen;
  for (size_t i = 0; i < frame.points.size(); ++i)
    if (frame.points[i] != kNoMapPoint)
      seen.emplace(frame.points[i], frame.features->descriptor(i));
  return seen;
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

Tracker::Tracker(Map& map, const Rig& rig, LocalMapper& mapper, const TrackingOptions& options,
                 KeyframeDatabase* database)
    : map_(map),
      rig_(rig),
      mapper_(mapper),
      options_(options),
      initializer_(rig, options.initializer),
      database_(database) {
  options_.pose.validate();
  if (database_) {
    relocalizer_ = std::make_unique<Relocalizer>(map_, *database_, rig_, options_.noise,
                                                 options_.pose, options_.relocalization);
  }
}

void Tracker::follow_map_corrections() {
  const uint64_t corrections = map_.corrections();
  if (corrections == seen_corrections_) return;
  seen_corrections_ = corrections;
  recent_centres_.clear();  // their world moved
  centres_in_other_maps_.clear();
  refused_jump_.reset();
  if (!last_frame_ || !last_frame_->cam_from_world || !last_anchor_) return;
  const auto reference = map_.keyframe_placement(last_anchor_->reference);
  if (!reference) return;
  const cubemap::Rigid3d moved =
      reference->place(last_anchor_->cam_from_reference, last_anchor_->scale);
  last_frame_->cam_from_world = moved;
  motion_.move_last(moved);
}

void Tracker::start_in_loaded_map() {
  reset_state();
  state_ = map_.num_keyframes() > 0 ? TrackingState::kLost : TrackingState::kNotInitialized;
}

void Tracker::reset_state() {
  initializer_.reset();
  motion_ = MotionModel();
  last_frame_.reset();
  reference_.reset();
  last_relocalization_index_.reset();
  pending_.reset();
  recent_centres_.clear();
  refused_jump_.reset();
  last_anchor_.reset();
  state_ = TrackingState::kNotInitialized;
}

void Tracker::reset() {
  mapper_.reset();  // waits until mapping is idle: nothing touches the map meanwhile
  const MapId young = map_.active_map();
  // With an atlas whose other maps hold keyframes, only the young map goes.
  const bool others = options_.atlas && map_.num_keyframes(young) < map_.num_keyframes();
  const std::vector<KeyFrameId> gone =
      others ? map_.keyframe_ids(young) : std::vector<KeyFrameId>{};
  {
    const auto update = map_.hold_for_update();  // nor a loop correction
    if (others)
      map_.remove_map(young);
    else
      map_.clear();
  }
  if (database_) {
    if (others)
      for (KeyFrameId kf : gone) database_->erase(kf);
    else
      database_->clear();
  }
  reset_state();
  // The other maps are still there to relocalize in, while a new map initializes.
  if (others)
    state_ = TrackingState::kLost;
  else
    centres_in_other_maps_.clear();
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
  // Lost in ground no map covers: the maps made so far are kept, the new one is active.
  if (map_.num_keyframes() > 0) {
    if (!recent_centres_.empty()) centres_in_other_maps_[map_.active_map()] = recent_centres_;
    recent_centres_.clear();
    map_.start_new_map();
    result.event = TrackingEvent::kNewMap;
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
  // A correction before the next frame re-anchors it here (not in a map tracked before).
  last_anchor_ = Anchor{kf2, cubemap::Rigid3d(), 1.0};
  last_keyframe_index_ = frame.index;
  motion_.update(std::nullopt);
  motion_.update(frame.cam_from_world, frame.timestamp);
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

bool Tracker::track_with_motion_model(Frame& frame, bool across_blackout) {
  const auto predicted = motion_.predict(frame.timestamp);
  if (!predicted || !last_frame_) return false;
  frame.cam_from_world = predicted;
  std::vector<MapPointId> candidates = linked_points(last_frame_->points);
  if (across_blackout && reference_) {
    // The camera may have gone far: the last frame's points and those of the reference
    // keyframe's neighbourhood.
    std::vector<KeyFrameId> around = map_.best_covisible(*reference_, 20);
    around.push_back(*reference_);
    candidates = map_.points_of(around);
  }
  // A prediction over several frame intervals is less sure: a wider window from the start.
  ProjectionSearchOptions search = options_.motion_search;
  const double intervals = motion_.intervals_until(frame.timestamp);
  if (intervals > 1.5) search.radius_px *= std::min(4.0, std::sqrt(intervals));
  // By the points' own descriptors; where they find too few, by the last frame's view too,
  // when that frame is the one before (after a gap or a blackout its view is not this one's).
  // The last frame's descriptors are gathered only when a search falls short (most frames
  // never need them).
  const bool consecutive = !across_blackout && intervals <= 1.5;
  std::optional<SeenDescriptors> seen;
  const auto search_with = [&](const ProjectionSearchOptions& o) {
    size_t n = search_by_projection(frame, *predicted, map_, candidates, rig_, o);
    if (consecutive && n < options_.seen_search_below * static_cast<double>(candidates.size())) {
      if (!seen) seen = seen_descriptors(*last_frame_);
      n += search_by_projection(frame, *predicted, map_, candidates, rig_, o, nullptr, &*seen);
    }
    return n;
  };
  size_t found = search_with(search);
  if (found < options_.min_motion_matches) {
    clear_matches(frame);
    ProjectionSearchOptions wide = search;
    wide.radius_px *= 2.0;
    found = search_with(wide);
  }
  if (found < options_.min_motion_matches) return false;
  const PoseOptimizationResult r =
      optimize_frame_pose(frame, map_, rig_, options_.noise, options_.pose);
  return r.success && r.num_inliers >= options_.min_pose_inliers;
}

bool Tracker::track_from_last_pose(Frame& frame) {
  if (!last_frame_ || !last_frame_->cam_from_world) return false;
  const cubemap::Rigid3d& last = *last_frame_->cam_from_world;
  frame.cam_from_world = last;
  ProjectionSearchOptions wide = options_.motion_search;
  wide.radius_px *= 2.0;
  const size_t found =
      search_by_projection(frame, last, map_, linked_points(last_frame_->points), rig_, wide);
  if (found < options_.min_motion_matches) {
    clear_matches(frame);
    return false;
  }
  const PoseOptimizationResult r =
      optimize_frame_pose(frame, map_, rig_, options_.noise, options_.pose);
  if (r.success && r.num_inliers >= options_.min_pose_inliers) return true;
  clear_matches(frame);
  return false;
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

bool Tracker::track_local_map(Frame& frame, bool recovery) {
  const LocalMap local = build_local_map(map_, frame, reference_, options_.local_map);
  if (local.reference) reference_ = local.reference;
  std::vector<MapPointId> visible = linked_points(frame.points);
  search_by_projection(frame, *frame.cam_from_world, map_, local.points, rig_,
                       options_.local_search, &visible);
  const std::vector<char> searched = linked_mask(frame.points);
  const PoseOptimizationResult r =
      optimize_frame_pose(frame, map_, rig_, options_.noise, options_.pose);
  last_outliers_.assign(frame.points.size(), 0);
  for (size_t i = 0; i < frame.points.size(); ++i)
    last_outliers_[i] = searched[i] && frame.points[i] == kNoMapPoint;
  // A pose not yet confirmed leaves the points' statistics alone.
  if (!pending_ && !recovery) map_.add_tracking_counts(visible, linked_points(frame.points));
  const size_t min_inliers =
      recovery ? options_.min_recovery_inliers : options_.min_local_map_inliers;
  const double ratio =
      recovery ? options_.min_recovery_inlier_ratio : options_.min_local_map_inlier_ratio;
  last_local_map_ratio_ =
      visible.empty() ? 0.0
                      : static_cast<double>(r.num_inliers) / static_cast<double>(visible.size());
  return r.success && r.num_inliers >= min_inliers &&
         static_cast<double>(r.num_inliers) >= ratio * static_cast<double>(visible.size());
}

bool Tracker::relocalize(Frame& frame, TrackedFrame& result) {
  clear_matches(frame);
  bool found = false;
  if (relocalizer_) {
    const RelocalizationResult r = relocalizer_->relocalize(frame, frame.index);
    result.relocalization = r;
    found = r.success;
    if (found) reference_ = r.keyframe;
    if (!found) result.note = "relocalization: " + r.reason;
  }
  if (!found) {
    // Near where track was lost: the reference keyframe from the last pose, under the same
    // checks (the only way without a vocabulary).
    clear_matches(frame);
    found = last_frame_ && track_reference_keyframe(frame, *last_frame_->cam_from_world);
    if (found) {
      result.relocalization.reset();
    } else {
      if (!relocalizer_) result.note = "reference keyframe matching failed";
      return false;
    }
  }
  if (!track_local_map(frame, true)) {
    result.note = "relocalized pose not confirmed by the local map";
    if (result.relocalization) result.relocalization->success = false;
    clear_matches(frame);
    return false;
  }
  // A place in another map of the atlas is weighed against where the camera was last seen
  // in that map (a jump when it never was).
  const std::optional<MapId> landed = result.relocalization && result.relocalization->success
                                          ? map_.map_of(result.relocalization->keyframe)
                                          : std::nullopt;
  const bool other_map = landed && *landed != map_.active_map();
  static const Centres kNone;
  const Centres* centres = &recent_centres_;
  if (other_map) {
    const auto it = centres_in_other_maps_.find(*landed);
    centres = it != centres_in_other_maps_.end() ? &it->second : &kNone;
  }
  const bool never_there = other_map && centres->empty();
  if (!centres->empty() || never_there) {
    // The reference keyframe from the last pose can converge on a look-alike too.
    const size_t support =
        result.relocalization ? result.relocalization->inliers : frame.num_matched();
    const Eigen::Vector3d centre = frame.cam_from_world->inverse().translation;
    double moved = std::numeric_limits<double>::infinity(), reach = 0.0;
    bool follows_refused = false;
    if (!never_there) {
      // How far could the camera have gone since it was last tracked (there)?
      const Centres& c = *centres;
      double top_speed = 0.0;
      for (size_t i = 1; i < c.size(); ++i) {
        const double dt = c[i].first - c[i - 1].first;
        if (dt > 0) top_speed = std::max(top_speed, (c[i].second - c[i - 1].second).norm() / dt);
      }
      const auto reach_after = [&](double since) {
        return options_.reach_factor * top_speed *
               (std::max(0.0, frame.timestamp - since) + options_.reach_slack_s);
      };
      reach = reach_after(c.back().first);
      moved = (centre - c.back().second).norm();
      // A place refused as a jump that keeps verifying is where the camera seems to go on
      // from it, and the reach from the last pose grows until it takes the place in: still
      // the jump.
      follows_refused =
          !other_map && refused_jump_ &&
          frame.timestamp - refused_jump_->first <= options_.refused_jump_memory_s &&
          (centre - refused_jump_->second).norm() <= reach_after(refused_jump_->first);
    }
    const bool jump = never_there || moved > reach || follows_refused;
    if (jump && (support < options_.jump_min_inliers ||
                 last_local_map_ratio_ < options_.jump_min_inlier_ratio)) {
      char note[256];
      if (never_there)
        std::snprintf(note, sizeof(note),
                      "relocalized in a map the camera was never in without decisive support "
                      "(%zu inliers, %.0f %% of the local map)",
                      support, 100.0 * last_local_map_ratio_);
      else
        std::snprintf(note, sizeof(note),
                      "relocalized %.1f m from the last pose (reach %.1f m)%s without decisive "
                      "support (%zu inliers, %.0f %% of the local map) at (%.2f %.2f %.2f)",
                      moved, reach, follows_refused ? ", on from a refused jump," : "", support,
                      100.0 * last_local_map_ratio_, centre.x(), centre.y(), centre.z());
      result.note = note;
      if (result.relocalization) result.relocalization->success = false;
      if (!other_map) refused_jump_.emplace(frame.timestamp, centre);
      clear_matches(frame);
      return false;
    }
  }
  return true;
}

void Tracker::decide_keyframe(const Frame& frame, TrackedFrame& result) {
  if (!reference_ || options_.localization_only) return;
  KeyframeSituation s;
  s.tracked_points = frame.num_matched();
  const size_t min_observations = map_.num_keyframes(map_.active_map()) <= 2 ? 2 : 3;
  s.reference_points = map_.num_points_with_observations(*reference_, min_observations);
  s.frames_since_keyframe = frame.index - last_keyframe_index_;
  // While loop closing holds mapping, no keyframe (ORB-SLAM: none while mapping is stopped).
  const bool paused = mapper_.paused();
  s.mapping_idle = !paused && mapper_.idle();
  if (!paused && should_insert_keyframe(s, options_.keyframes)) {
    insert_keyframe(frame, result);
  } else if (should_interrupt_mapping(s, options_.keyframes)) {
    mapper_.interrupt_bundle();  // so that one of the next frames can be a keyframe
    wait_for_mapping_ = options_.wait_for_mapping;
  }
}

void Tracker::insert_keyframe(const Frame& frame, TrackedFrame& result,
                              std::optional<KeyFrameId> relocalized_against) {
  const KeyFrameId kf =
      map_.add_keyframe_with_points(frame.index, frame.timestamp, *frame.cam_from_world,
                                    frame.features, frame.points, relocalized_against);
  keyframes_to_map_.push_back(kf);  // to the mapper once the frame is done
  reference_ = kf;
  last_keyframe_index_ = frame.index;
  result.new_keyframe = kf;
  result.reference = kf;
  result.cam_from_reference = cubemap::Rigid3d();  // the keyframe's pose is the frame's
  result.reference_scale = 1.0;
}

TrackedFrame Tracker::track(const Frame& input) {
  const size_t keypoints = input.features ? input.features->size() : 0;
  if (keypoints < options_.min_informative_keypoints) {
    // Nothing to track on: a covered lens, a blank or black frame. Reported, not tracked.
    TrackedFrame result;
    result.index = input.index;
    result.timestamp = input.timestamp;
    result.event = TrackingEvent::kUninformative;
    result.note = "uninformative frame (" + std::to_string(keypoints) + " keypoints)";
    // The motion model is kept: once the view comes back, it predicts across the blackout.
    if (state_ == TrackingState::kOk) state_ = TrackingState::kLost;
    pending_.reset();
    result.state = state_;
    return result;
  }
  bool reset_now = false;
  const size_t active_keyframes = map_.num_keyframes(map_.active_map());
  if (state_ == TrackingState::kLost && !options_.localization_only && active_keyframes > 0 &&
      active_keyframes <= options_.reset_keyframes) {
    reset();
    reset_now = true;
  }
  if (state_ == TrackingState::kNotInitialized) {
    // A new map: nothing corrects it yet, and mapping may refine the initial pair at once.
    TrackedFrame init = initialize(input);
    if (reset_now) init.event = TrackingEvent::kReset;
    return init;
  }
  TrackedFrame reported;
  {
    // One world for the whole frame: no correction moves the map while it is tracked.
    const auto steady = map_.hold_steady();
    follow_map_corrections();
    reported = track_in_steady_map(input);
  }
  if (options_.atlas && !options_.localization_only && state_ == TrackingState::kLost &&
      !pending_) {
    // Lost, and no map recognizes the place: the frame starts a new map as well (atlas). A
    // relocalization found later in any map stops it.
    TrackedFrame init = initialize(input);
    if (init.state == TrackingState::kOk) {
      init.event = reset_now ? TrackingEvent::kReset : TrackingEvent::kNewMap;
      reported = std::move(init);
    } else if (reported.note.empty()) {
      reported.note = init.note;
    }
  } else if (state_ == TrackingState::kOk || pending_) {
    initializer_.reset();
  }
  // Mapping (and in synchronous mode loop closing with it) takes the gate itself.
  for (KeyFrameId kf : keyframes_to_map_) mapper_.enqueue(kf);
  keyframes_to_map_.clear();
  if (wait_for_mapping_) {
    // The next frame finds mapping ready for its keyframe (the gate is not held here).
    wait_for_mapping_ = false;
    const auto start = std::chrono::steady_clock::now();
    mapper_.wait_until_accepting();
    reported.mapping_wait_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  return reported;
}

TrackedFrame Tracker::track_in_steady_map(const Frame& input) {
  TrackedFrame result;
  result.index = input.index;
  result.timestamp = input.timestamp;
  Frame frame = input;
  clear_matches(frame);
  const bool was_ok = state_ == TrackingState::kOk;
  bool ok = false;
  if (was_ok) {
    const bool recent_relocalization =
        last_relocalization_index_ &&
        frame.index < *last_relocalization_index_ + options_.frames_after_relocalization;
    bool recovery = false;
    if (motion_.has_velocity()) ok = track_with_motion_model(frame);
    // Right after a relocalization there is no velocity yet: the last frame's points where
    // they were (its reference keyframe may have been seen from elsewhere).
    if (!ok && !motion_.has_velocity() && last_frame_) ok = track_from_last_pose(frame);
    if (!ok && last_frame_) {
      clear_matches(frame);
      ok = track_reference_keyframe(frame, *last_frame_->cam_from_world);
      recovery = true;
      if (!ok) result.note = "reference keyframe matching failed";
    }
    if (ok) {
      ok = track_local_map(frame, recovery || recent_relocalization);
      if (!ok) result.note = "too few inliers in the local map";
    }
    // Lost on this frame: it may already see a mapped place again (after a gap in the stream).
    if (!ok && relocalizer_) {
      ok = relocalize(frame, result);
      if (ok) result.event = TrackingEvent::kRelocalized;
    }
  } else {
    // After a blackout (frames without information) the motion model may still know where
    // the camera went; its pose must pass the recovery check like any other.
    if (motion_.has_velocity() && last_frame_ &&
        frame.timestamp - last_frame_->timestamp <= options_.max_blackout_prediction_s) {
      ok = track_with_motion_model(frame, true) && track_local_map(frame, true);
      if (ok) result.event = TrackingEvent::kRecovered;
    }
    if (!ok) {
      ok = relocalize(frame, result);
      if (ok) result.event = TrackingEvent::kRelocalized;
    }
  }
  const bool recovered =
      result.event == TrackingEvent::kRelocalized || result.event == TrackingEvent::kRecovered;
  if (result.event == TrackingEvent::kRelocalized) last_relocalization_index_ = frame.index;
  if (!ok && was_ok && !pending_) result.event = TrackingEvent::kLost;
  state_ = ok ? TrackingState::kOk : TrackingState::kLost;
  result.state = state_;
  if (!ok) {
    if (pending_) result.note = "recovery not confirmed: " + result.note;
    pending_.reset();
    motion_.update(std::nullopt);
    return result;
  }
  result.note.clear();
  if (result.event == TrackingEvent::kRelocalized) motion_.update(std::nullopt);
  motion_.update(frame.cam_from_world, frame.timestamp);
  if (!pending_ && !recovered) decide_keyframe(frame, result);
  result.cam_from_world = frame.cam_from_world;
  result.tracked_points = frame.num_matched();
  result.keypoint_states.assign(frame.points.size(), kKeypointFree);
  for (size_t i = 0; i < frame.points.size(); ++i) {
    if (frame.points[i] != kNoMapPoint)
      result.keypoint_states[i] = kKeypointMatched;
    else if (i < last_outliers_.size() && last_outliers_[i])
      result.keypoint_states[i] = kKeypointOutlier;
  }
  last_anchor_.reset();
  if (reference_) {
    if (const auto ref = map_.keyframe_placement(*reference_)) {
      result.reference = reference_;
      result.cam_from_reference = *frame.cam_from_world * ref->cam_from_world.inverse();
      result.reference_scale = ref->scale;
      last_anchor_ = Anchor{*reference_, result.cam_from_reference, ref->scale};
    }
  }
  last_frame_ = std::move(frame);
  TrackedFrame reported = confirm_recovery(std::move(result), recovered);
  // A confirmed relocalization in another map of the atlas makes that map active.
  if (!reported.earlier.empty() && reference_)
    if (const auto landed = map_.map_of(*reference_); landed && *landed != map_.active_map()) {
      if (!recent_centres_.empty()) centres_in_other_maps_[map_.active_map()] = recent_centres_;
      centres_in_other_maps_.erase(*landed);
      map_.set_active_map(*landed);
      recent_centres_.clear();  // the old map's centres are in another frame
      for (const TrackedFrame* f : {&reported.earlier.front(), &reported})
        if (f->cam_from_world)
          recent_centres_.emplace_back(f->timestamp, f->cam_from_world->inverse().translation);
    }
  // A confirmed recovery becomes a keyframe at once: the map grows again from the place
  // found, while the old points are still matched.
  if (!reported.earlier.empty() && !reported.new_keyframe && !options_.localization_only) {
    std::optional<KeyFrameId> against;
    if (reported.event == TrackingEvent::kRelocalized && reported.relocalization &&
        reported.relocalization->success)
      against = reported.relocalization->keyframe;
    insert_keyframe(*last_frame_, reported, against);
  }
  return reported;
}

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

TrackedFrame Tracker::confirm_recovery(TrackedFrame result, bool recovered) {
  // Frames that must track after a recovery of this kind before it is reported.
  const auto confirmation = [this](TrackingEvent event) {
    return event == TrackingEvent::kRecovered ? options_.blackout_confirmation_frames
                                              : options_.recovery_confirmation_frames;
  };
  if (recovered && confirmation(result.event) > 0) {
    // Held back until the next frames track too: repeated structure can verify a wrong
    // place on one frame, but the wrong place does not hold as the camera moves on.
    pending_ = PendingRecovery{result.event, result.relocalization, {result}};
    return held_back(result);
  }
  const auto remember = [this](const TrackedFrame& f) {
    recent_centres_.emplace_back(f.timestamp, f.cam_from_world->inverse().translation);
    while (recent_centres_.size() > 30) recent_centres_.pop_front();
  };
  if (!pending_) {
    remember(result);
    return result;
  }
  pending_->frames.push_back(result);
  if (pending_->frames.size() <= confirmation(pending_->event)) return held_back(result);
  // Confirmed: this frame reports the recovery and the frames held back since.
  result.event = pending_->event;
  result.relocalization = pending_->relocalization;
  for (const TrackedFrame& f : pending_->frames) remember(f);
  refused_jump_.reset();
  pending_->frames.pop_back();
  result.earlier = std::move(pending_->frames);
  pending_.reset();
  return result;
}

}  // namespace cubemap_slam
