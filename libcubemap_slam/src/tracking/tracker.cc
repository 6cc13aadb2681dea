#include "cubemap_slam/tracking/tracker.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <tuple>

#include "cubemap_slam/init/initial_map.h"
#include "cubemap_slam/tracking/map_reset.h"

namespace cubemap_slam {
namespace {

/// The pose a fraction of the way from a to b (camera centres on the line, slerped rotation).
cubemap::Rigid3d interpolate(const cubemap::Rigid3d& a, const cubemap::Rigid3d& b, double f) {
  const cubemap::Rigid3d wa = a.inverse(), wb = b.inverse();
  const cubemap::Rigid3d world_from_cam(wa.rotation.slerp(f, wb.rotation),
                                        (1 - f) * wa.translation + f * wb.translation);
  return world_from_cam.inverse();
}

}  // namespace

Tracker::Tracker(Map& map, const Rig& rig, LocalMapper& mapper, const TrackingOptions& options,
                 KeyframeDatabase* database)
    : map_(map),
      rig_(rig),
      mapper_(mapper),
      options_(options),
      initializer_(rig, options.initializer),
      rig_initializer_(rig, options.partners, options.rig_initializer),
      database_(database),
      confirmation_(options.confirmation),
      reach_(options.reach) {
  options_.pose.validate();
  if (database_) {
    // A rig relocalizes on every camera's features (non-central absolute pose).
    RelocalizationOptions relocalization = options_.relocalization;
    relocalization.partners = options_.partners;
    relocalizer_ = std::make_unique<Relocalizer>(map_, *database_, rig_, options_.noise,
                                                 options_.pose, relocalization);
  }
}

// --- The states ---------------------------------------------------------------------------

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
    confirmation_.cancel();
    result.state = state_;
    return result;
  }
  // Lost with a map too young to relocalize in: it goes, and the stream initializes again.
  bool reset_now = false;
  // (A rig's keyframe counts once: its partners' keyframes beside it are the same instant.)
  const size_t active_keyframes = map_.num_base_keyframes(map_.active_map());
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
      !confirmation_.pending()) {
    // Lost, and no map recognizes the place: the frame starts a new map as well (atlas). A
    // relocalization found later in any map stops it.
    TrackedFrame init = initialize(input);
    if (init.state == TrackingState::kOk) {
      init.event = reset_now ? TrackingEvent::kReset : TrackingEvent::kNewMap;
      reported = std::move(init);
    } else if (reported.note.empty()) {
      reported.note = init.note;
    }
  } else if (state_ == TrackingState::kOk || confirmation_.pending()) {
    reset_initializers();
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

void Tracker::begin_new_map(TrackedFrame& result) {
  // The last local map was of the map tracking was lost in (perhaps for this very frame).
  last_local_points_.reset();
  // Lost in ground no map covers: the maps made so far are kept, the new one is active.
  if (map_.num_keyframes() == 0) return;
  reach_.leave(map_.active_map());
  map_.start_new_map();
  result.event = TrackingEvent::kNewMap;
}

void Tracker::start_on_keyframe(const Frame& input, KeyFrameId kf, TrackedFrame& result) {
  // The keyframe as local mapping left it (synchronous mapping refines it at once).
  const KeyFrame keyframe = map_.keyframe(kf).value();
  Frame frame = input;
  frame.partner_features.clear();
  frame.points = keyframe.points;
  frame.cam_from_world = keyframe.cam_from_world;
  reset_initializers();
  state_ = TrackingState::kOk;
  reference_ = kf;
  // A correction before the next frame re-anchors it here (not in a map tracked before).
  last_anchor_ = Anchor{kf, cubemap::Rigid3d(), 1.0};
  last_keyframe_index_ = frame.index;
  motion_.update(std::nullopt);
  motion_.update(frame.cam_from_world, frame.timestamp);
  last_frame_ = frame;
  result.state = state_;
  result.cam_from_world = frame.cam_from_world;
  result.tracked_points = frame.num_matched();
  result.reference = kf;
  result.new_keyframe = kf;
}

std::optional<TrackedFrame> Tracker::initialize_from_stereo(const Frame& input) {
  if (!input.features) return std::nullopt;
  // The partner giving the most stereo points. (Pooling the points of partners that each
  // give too few, as a three-camera rig's narrow overlaps do, made maps of the fields' edges
  // only; on rendered rigs they were lost within frames.)
  TwoViewInitialization init;
  uint32_t camera = 0;
  const size_t partners = std::min(options_.partners.size(), input.partner_features.size());
  for (size_t k = 0; k < partners; ++k) {
    if (!input.partner_features[k]) continue;
    TwoViewInitialization candidate =
        initialize_stereo(*input.features, rig_.faces(), *input.partner_features[k]->get(),
                          rig_.faces(), options_.partners[k], options_.stereo);
    if (candidate.success && (!init.success || candidate.points.size() > init.points.size())) {
      init = std::move(candidate);
      camera = static_cast<uint32_t>(k + 1);
    }
  }
  if (!init.success) return std::nullopt;
  TrackedFrame result;
  result.index = input.index;
  result.timestamp = input.timestamp;
  begin_new_map(result);
  // The partner's keyframe at the same instant; the other partners' beside it, observing
  // the points they see.
  const auto [kf, partner_kf] = build_initial_map(
      map_, init, input.features, input.index, input.timestamp,
      input.partner_features[camera - 1]->get(), input.index, input.timestamp, camera);
  Frame first = input;
  first.cam_from_world = cubemap::Rigid3d();
  reference_ = kf;
  add_stereo_partners(kf, first, camera);
  mapper_.enqueue(kf);
  mapper_.enqueue(partner_kf);
  start_on_keyframe(input, kf, result);
  return result;
}

bool Tracker::make_metric(StreamInitialization& init) const {
  if (options_.partners.empty()) return false;
  std::vector<StereoDepth> depths;
  for (const auto& [number, frame] : {std::pair{1, &init.first}, std::pair{2, &init.second}}) {
    if (!frame->features) continue;
    const size_t partners = std::min(options_.partners.size(), frame->partner_features.size());
    for (size_t k = 0; k < partners; ++k) {
      if (!frame->partner_features[k]) continue;
      for (const StereoMatch& m :
           match_stereo(*frame->features, rig_.faces(), *frame->partner_features[k]->get(),
                        rig_.faces(), options_.partners[k], options_.stereo.matching))
        depths.push_back({number, m.keypoint0, m.point.norm()});
    }
  }
  const std::optional<double> scale =
      metric_scale(init.result, depths, options_.stereo.min_scale_points);
  if (!scale) return false;
  scale_initialization(init.result, *scale);
  return true;
}

TrackedFrame Tracker::initialize(const Frame& input) {
  if (std::optional<TrackedFrame> stereo = initialize_from_stereo(input)) return *stereo;
  TrackedFrame result;
  result.index = input.index;
  result.timestamp = input.timestamp;
  std::optional<StreamInitialization> init = initializer_.add(input);
  if (!init) {
    // A rig whose camera 0 sees no parallax yet (a start that only turns) may see it across
    // its cameras.
    if (std::optional<RigStreamInitialization> rig = rig_initializer_.add(input))
      return initialize_from_rig(input, *rig);
    result.note = initializer_.last_failure();
    if (!rig_initializer_.last_failure().empty())
      result.note += "; " + rig_initializer_.last_failure();
    return result;
  }
  // On a rig whose partners saw too little of the view in stereo for a map of their own: the
  // monocular map made metric by the depths they did see.
  const bool metric = make_metric(*init);
  begin_new_map(result);
  const auto [kf1, kf2] = build_initial_map(
      map_, init->result, init->first.features, init->first.index, init->first.timestamp,
      init->second.features, init->second.index, init->second.timestamp);
  if (metric) {
    for (const auto& [kf, frame, pose] :
         {std::tuple{kf1, &init->first, cubemap::Rigid3d()},
          std::tuple{kf2, &init->second, init->result.cam2_from_world}}) {
      Frame f = *frame;
      f.cam_from_world = pose;
      f.points = map_.keyframe(kf)->points;
      reference_ = kf;
      add_stereo_partners(kf, f);
    }
  }
  mapper_.enqueue(kf1);
  mapper_.enqueue(kf2);
  start_on_keyframe(input, kf2, result);
  report_initial_frames(init->first, kf1, kf2, init->between, false, result);
  return result;
}

TrackedFrame Tracker::initialize_from_rig(const Frame& input, const RigStreamInitialization& init) {
  TrackedFrame result;
  result.index = input.index;
  result.timestamp = input.timestamp;
  begin_new_map(result);
  const size_t partners = options_.partners.size();
  rig_pair_map_ = map_.active_map();
  const auto [kf1, kf2] = build_rig_initial_map(
      map_, init.result, init.first.camera_features(partners), init.first.index,
      init.first.timestamp, init.second.camera_features(partners), init.second.index,
      init.second.timestamp, options_.partners, options_.stereo.min_keyframe_points);
  mapper_.enqueue(kf1);
  mapper_.enqueue(kf2);
  start_on_keyframe(input, kf2, result);
  report_initial_frames(init.first, kf1, kf2, init.between, true, result);
  return result;
}

void Tracker::report_initial_frames(const Frame& first, KeyFrameId kf1, KeyFrameId kf2,
                                    const std::vector<Frame>& between, bool every_camera,
                                    TrackedFrame& result) {
  const Frame& frame = *last_frame_;
  TrackedFrame origin;
  origin.index = first.index;
  origin.timestamp = first.timestamp;
  origin.state = TrackingState::kOk;
  origin.cam_from_world = cubemap::Rigid3d();
  origin.tracked_points = map_.num_points_with_observations(kf1, 1);
  origin.reference = kf1;
  origin.new_keyframe = kf1;
  result.earlier.push_back(origin);
  // The frames between the pair, against the initial map from the interpolated pose.
  const double span = frame.timestamp - first.timestamp;
  const std::vector<MapPointId> initial_points = map_.points_of({kf1, kf2});
  const auto kf1_pose = map_.keyframe_pose(kf1);
  for (const Frame& offered : between) {
    const double f = span > 0 ? (offered.timestamp - first.timestamp) / span : 0.5;
    TrackedFrame t;
    t.index = offered.index;
    t.timestamp = offered.timestamp;
    Frame b = offered;
    const cubemap::Rigid3d guess = interpolate(cubemap::Rigid3d(), *frame.cam_from_world, f);
    if (!kf1_pose || !track_against_initial_map(
                         b, guess, initial_points, map_, rig_, options_,
                         every_camera ? options_.partners : std::vector<cubemap::Rigid3d>{})) {
      t.note = "not tracked against the initial map";
    } else {
      t.state = TrackingState::kOk;
      t.cam_from_world = b.cam_from_world;
      t.tracked_points = b.num_matched();
      t.reference = kf1;
      t.cam_from_reference = *b.cam_from_world * kf1_pose->inverse();
    }
    result.earlier.push_back(t);
  }
}

TrackedFrame Tracker::track_in_steady_map(const Frame& input) {
  TrackedFrame result;
  result.index = input.index;
  result.timestamp = input.timestamp;
  Frame frame = input;
  clear_matches(frame);
  const bool was_ok = state_ == TrackingState::kOk;
  const bool ok = was_ok ? track_while_ok(frame, result) : track_while_lost(frame, result);
  const bool recovered =
      result.event == TrackingEvent::kRelocalized || result.event == TrackingEvent::kRecovered;
  if (result.event == TrackingEvent::kRelocalized) last_relocalization_index_ = frame.index;
  if (!ok && was_ok && !confirmation_.pending()) result.event = TrackingEvent::kLost;
  state_ = ok ? TrackingState::kOk : TrackingState::kLost;
  result.state = state_;
  if (!ok) {
    if (confirmation_.pending()) result.note = "recovery not confirmed: " + result.note;
    confirmation_.cancel();
    motion_.update(std::nullopt);
    return result;
  }
  result.note.clear();
  if (result.event == TrackingEvent::kRelocalized) motion_.update(std::nullopt);
  motion_.update(frame.cam_from_world, frame.timestamp);
  if (!confirmation_.pending() && !recovered) decide_keyframe(frame, result);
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
  TrackedFrame reported = confirmation_.pass(std::move(result), recovered);
  const bool confirmed = !reported.earlier.empty();
  if (confirmed) {
    reach_.recovery_confirmed();
    follow_into_landed_map();
  }
  for (const TrackedFrame& f : reported.earlier)
    if (f.cam_from_world) reach_.remember(f.timestamp, f.cam_from_world->inverse().translation);
  if (reported.cam_from_world)
    reach_.remember(reported.timestamp, reported.cam_from_world->inverse().translation);
  // A confirmed recovery becomes a keyframe at once: the map grows again from the place
  // found, while the old points are still matched.
  if (confirmed && !reported.new_keyframe && !options_.localization_only) {
    std::optional<KeyFrameId> against;
    if (reported.event == TrackingEvent::kRelocalized && reported.relocalization &&
        reported.relocalization->success)
      against = reported.relocalization->keyframe;
    insert_keyframe(*last_frame_, reported, against);
  }
  return reported;
}

bool Tracker::track_while_ok(Frame& frame, TrackedFrame& result) {
  const bool recent_relocalization =
      last_relocalization_index_ &&
      frame.index < *last_relocalization_index_ + options_.frames_after_relocalization;
  bool recovery = false;
  bool ok = false;
  if (motion_.has_velocity() && last_frame_)
    ok = track_with_motion_model(frame, motion_, *last_frame_, reference_, map_, rig_, options_,
                                 false);
  // Right after a relocalization there is no velocity yet: the last frame's points where
  // they were (its reference keyframe may have been seen from elsewhere).
  if (!ok && !motion_.has_velocity() && last_frame_)
    ok = track_from_last_pose(frame, *last_frame_, map_, rig_, options_);
  if (!ok && last_frame_) {
    clear_matches(frame);
    const auto kf = reference_ ? map_.keyframe(*reference_) : std::nullopt;
    ok = kf &&
         track_reference_keyframe(frame, *kf, *last_frame_->cam_from_world, map_, rig_, options_);
    recovery = true;
    if (!ok) result.note = "reference keyframe matching failed";
  }
  if (ok) {
    ok = track_local_map(frame, recovery || recent_relocalization);
    if (!ok) result.note = "too few inliers in the local map";
  } else if (!options_.partners.empty() && motion_.has_velocity()) {
    // Camera 0 may see too little of a rig's map (a back-to-back rig turning, its map so far
    // mostly the other camera's): the predicted pose, searched in the local map on every
    // camera, must pass as a recovery.
    clear_matches(frame);
    frame.cam_from_world = motion_.predict(frame.timestamp);
    ok = frame.cam_from_world && track_local_map(frame, true, /*every_camera=*/true);
    if (ok) result.note.clear();
  }
  // Lost on this frame: it may already see a mapped place again (after a gap in the stream).
  if (!ok && relocalizer_) {
    ok = relocalize(frame, result);
    if (ok) result.event = TrackingEvent::kRelocalized;
  }
  return ok;
}

bool Tracker::track_while_lost(Frame& frame, TrackedFrame& result) {
  // After a blackout (frames without information) the motion model may still know where
  // the camera went; its pose must pass the recovery check like any other.
  if (motion_.has_velocity() && last_frame_ &&
      frame.timestamp - last_frame_->timestamp <= options_.max_blackout_prediction_s &&
      track_with_motion_model(frame, motion_, *last_frame_, reference_, map_, rig_, options_,
                              true) &&
      track_local_map(frame, true)) {
    result.event = TrackingEvent::kRecovered;
    return true;
  }
  if (!relocalize(frame, result)) return false;
  result.event = TrackingEvent::kRelocalized;
  return true;
}

// --- Steps --------------------------------------------------------------------------------

bool Tracker::track_local_map(Frame& frame, bool recovery, bool every_camera) {
  LocalMap local = build_local_map(map_, frame, reference_, options_.local_map);
  if (local.reference) reference_ = local.reference;
  std::vector<MapPointId> visible = linked_points(frame.points);
  search_by_projection(frame, *frame.cam_from_world, map_, local.points, rig_,
                       options_.local_search, &visible);
  const std::vector<char> searched = linked_mask(frame.points);
  search_partners(frame, local.points, &visible, every_camera);
  if (!options_.partners.empty()) last_local_points_.emplace(frame.index, std::move(local.points));
  const PoseOptimizationResult r =
      optimize_frame_pose(frame, map_, rig_, options_.noise, options_.pose, options_.partners);
  last_outliers_.assign(frame.points.size(), 0);
  for (size_t i = 0; i < frame.points.size(); ++i)
    last_outliers_[i] = searched[i] && frame.points[i] == kNoMapPoint;
  // A pose not yet confirmed leaves the points' statistics alone.
  if (!confirmation_.pending() && !recovery) {
    map_.add_tracking_counts(visible, frame.matched_points());
  }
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

void Tracker::search_partners(Frame& frame, const std::vector<MapPointId>& local,
                              std::vector<MapPointId>* visible, bool always) {
  frame.partner_points.clear();
  if (!always && frame.num_matched() >= options_.partner_tracking_below) return;
  search_partners_by_projection(frame, options_.partners, map_, local, rig_, options_.local_search,
                                visible);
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
    const auto kf = reference_ ? map_.keyframe(*reference_) : std::nullopt;
    found =
        last_frame_ && kf &&
        track_reference_keyframe(frame, *kf, *last_frame_->cam_from_world, map_, rig_, options_);
    if (!found) {
      if (!relocalizer_) result.note = "reference keyframe matching failed";
      return false;
    }
    result.relocalization.reset();
  }
  if (!track_local_map(frame, true)) {
    result.note = "relocalized pose not confirmed by the local map";
    if (result.relocalization) result.relocalization->success = false;
    clear_matches(frame);
    return false;
  }
  // Within the camera's reach of where it was last seen (in the map it landed in)?
  RelocalizedPose pose;
  pose.timestamp = frame.timestamp;
  pose.centre = frame.cam_from_world->inverse().translation;
  if (result.relocalization && result.relocalization->success)
    if (const auto landed = map_.map_of(result.relocalization->keyframe);
        landed && *landed != map_.active_map())
      pose.other_map = landed;
  // The reference keyframe from the last pose can converge on a look-alike too.
  pose.inliers = result.relocalization ? result.relocalization->inliers : frame.num_matched();
  pose.local_map_ratio = last_local_map_ratio_;
  if (const auto refused = reach_.refuse(pose)) {
    result.note = *refused;
    if (result.relocalization) result.relocalization->success = false;
    clear_matches(frame);
    return false;
  }
  return true;
}

void Tracker::follow_into_landed_map() {
  if (!reference_) return;
  const auto landed = map_.map_of(*reference_);
  if (!landed || *landed == map_.active_map()) return;
  reach_.leave(map_.active_map());
  reach_.enter(*landed);
  map_.set_active_map(*landed);
}

void Tracker::decide_keyframe(const Frame& frame, TrackedFrame& result) {
  if (!reference_ || options_.localization_only) return;
  KeyframeSituation s;
  s.tracked_points = frame.num_matched();
  // ORB-SLAM's: points seen twice while the map is its initial pair, else three times. The
  // rig's own initialization is a pair of instants with their partners' keyframes beside them.
  const MapId active = map_.active_map();
  const bool initial_pair = map_.num_keyframes(active) <= 2 ||
                            (rig_pair_map_ == active && map_.num_base_keyframes(active) <= 2);
  const size_t min_observations = initial_pair ? 2 : 3;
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
  add_stereo_partners(kf, frame);
  reference_ = kf;
  last_keyframe_index_ = frame.index;
  result.new_keyframe = kf;
  result.reference = kf;
  result.cam_from_reference = cubemap::Rigid3d();  // the keyframe's pose is the frame's
  result.reference_scale = 1.0;
}

void Tracker::add_stereo_partners(KeyFrameId kf, const Frame& frame, uint32_t skip) {
  if (!frame.features || !frame.cam_from_world) return;
  const size_t partners = std::min(options_.partners.size(), frame.partner_features.size());
  if (partners == 0) return;
  // The local map the frame was just tracked against (a new map's first frame builds one).
  if (!last_local_points_ || last_local_points_->first != frame.index)
    last_local_points_.emplace(frame.index,
                               build_local_map(map_, frame, reference_, options_.local_map).points);
  const std::vector<MapPointId>& local = last_local_points_->second;
  bool added = false;
  for (size_t k = 0; k < partners; ++k) {
    const uint32_t camera = static_cast<uint32_t>(k + 1);
    if (camera == skip || !frame.partner_features[k]) continue;
    const std::shared_ptr<const FrameFeatures>& features = frame.partner_features[k]->get();
    // The local map's points the partner sees: projected with the rig's pose, matched in a
    // window around the prediction. No new points from the pair's own triangulation: keeping
    // those with enough parallax keeps the far ones whose noise made the parallax larger,
    // depths biased low, and on rendered streets the scale then drifted by 1-2 % over 50 m
    // (0.1 % without them); mapping triangulates new points across keyframes.
    Frame seen(frame.index, frame.timestamp, features);
    if (k < frame.partner_points.size() && !frame.partner_points[k].empty())
      seen.points = frame.partner_points[k];  // tracked with the frame
    else
      search_by_projection(seen, options_.partners[k] * *frame.cam_from_world, map_, local, rig_,
                           options_.local_search);
    if (seen.num_matched() < options_.stereo.min_keyframe_points) continue;
    const KeyFrameId partner =
        map_.add_partner_keyframe(kf, camera, options_.partners[k], features);
    for (size_t i = 0; i < seen.points.size(); ++i)
      if (seen.points[i] != kNoMapPoint) map_.try_add_observation(seen.points[i], partner, i);
    map_.update_connections(partner);
    added = true;
  }
  if (added) map_.update_connections(kf);
}

// --- The map changing under the tracker ---------------------------------------------------

void Tracker::follow_map_corrections() {
  const uint64_t corrections = map_.corrections();
  if (corrections == seen_corrections_) return;
  seen_corrections_ = corrections;
  reach_.forget_all();  // their world moved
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
  reset_initializers();
  motion_ = MotionModel();
  last_frame_.reset();
  reference_.reset();
  last_relocalization_index_.reset();
  confirmation_.cancel();
  reach_.forget_active();
  last_anchor_.reset();
  last_local_points_.reset();
  rig_pair_map_.reset();
  state_ = TrackingState::kNotInitialized;
}

void Tracker::reset() {
  const bool others = discard_active_map(map_, mapper_, database_, options_.atlas);
  reset_state();
  // The other maps are still there to relocalize in, while a new map initializes.
  if (others)
    state_ = TrackingState::kLost;
  else
    reach_.forget_all();
}

}  // namespace cubemap_slam
