// The tracker's states on the hand-built circle walk (support/circle_walk.h), mapped up to
// keyframe 24 and loaded as a saved map is: the first frames relocalize, are held back until
// five more track, then every frame tracks on; after a blackout, a relocalization far from
// the last pose is accepted only on decisive support (a look-alike place seen thinly is
// refused), one within reach of the last pose on the same support is accepted.
#include <gtest/gtest.h>

#include <iostream>
#include <memory>

#include "cubemap_slam/mapping/local_mapper.h"
#include "cubemap_slam/tracking/tracker.h"
#include "support/circle_walk.h"

namespace cubemap_slam {
namespace {

using test::CircleWalk;
using test::default_vocabulary;
using test::FarSide;

/// The walk's map up to keyframe 24, a tracker started in it, and frames to feed it.
class TrackerOnTheWalk {
 public:
  explicit TrackerOnTheWalk(FarSide far = FarSide::kOwn,
                            const TrackingOptions& options = TrackingOptions())
      : walk_(default_vocabulary(), far),
        built_([&] {
          for (int i = 0; i < test::kUndrifted; ++i) walk_.add_next();
          return true;
        }()),
        mapper_(walk_.map, walk_.rig),
        tracker_(walk_.map, walk_.rig, mapper_, options, &walk_.database) {
    tracker_.start_in_loaded_map();
  }

  /// Tracks a frame at `along` seen out to `sight_m`, `dt` seconds after the previous one.
  TrackedFrame track(double along, double sight_m = test::kSightM, double dt = 0.1) {
    std::vector<size_t> seen;
    time_ += dt;
    const Frame frame(
        index_++, time_,
        test::observe(walk_.rig, walk_.world(), test::circle_pose(along), &seen, sight_m));
    TrackedFrame t = tracker_.track(frame);
    std::cout << "frame " << frame.index << " at " << along << ": " << state_name(t.state) << " "
              << event_name(t.event) << " " << t.note;
    if (t.relocalization)
      std::cout << " (relocalization: " << t.relocalization->inliers << " inliers)";
    std::cout << "\n";
    return t;
  }
  /// Distance (m) of a tracked pose from the truth at `along` (the map's frame is the true one
  /// up to keyframe 24).
  const Map& map() const { return walk_.map; }
  static double error_m(const TrackedFrame& t, double along) {
    return (t.cam_from_world->inverse().translation -
            test::circle_pose(along).inverse().translation)
        .norm();
  }

 private:
  CircleWalk walk_;
  bool built_;
  LocalMapper mapper_;
  Tracker tracker_;
  uint64_t index_ = 0;
  double time_ = 100.0;
};

TEST(Tracker, RelocalizesInALoadedMapConfirmsAndTracksOn) {
  TrackerOnTheWalk t;
  // 1.2 m/s along the circle from keyframe 8's place.
  const TrackedFrame first = t.track(8.0);
  EXPECT_EQ(first.state, TrackingState::kLost);  // held back until confirmed
  EXPECT_EQ(first.note, "recovery to be confirmed");
  size_t confirmed_at = 0, tracked = 0;
  double worst_m = 0.0;
  for (int k = 1; k < 20; ++k) {
    const double along = 8.0 + 0.25 * k;
    const TrackedFrame f = t.track(along);
    if (f.event == TrackingEvent::kRelocalized) {
      confirmed_at = k;
      EXPECT_EQ(f.earlier.size(), 5u);  // the relocalized frame and the four held after it
      EXPECT_TRUE(f.relocalization && f.relocalization->success);
      EXPECT_GE(f.relocalization ? f.relocalization->inliers : 0, 150u);  // measured: 386
      // It becomes a keyframe that keeps the keyframe it was relocalized against (or, once
      // mapping culled that one, its parent).
      ASSERT_TRUE(f.new_keyframe && f.relocalization);
      const auto kf = t.map().keyframe(*f.new_keyframe);
      ASSERT_TRUE(kf && kf->relocalized_against);
      std::cout << "relocalized against keyframe " << f.relocalization->keyframe
                << (t.map().has_keyframe(f.relocalization->keyframe) ? "" : " (culled since)")
                << ", the new keyframe keeps " << *kf->relocalized_against << "\n";
      if (t.map().has_keyframe(f.relocalization->keyframe))
        EXPECT_EQ(*kf->relocalized_against, f.relocalization->keyframe);
      else
        EXPECT_NEAR(static_cast<double>(*kf->relocalized_against),
                    static_cast<double>(f.relocalization->keyframe), 3.0);
    }
    if (f.state != TrackingState::kOk) continue;
    ++tracked;
    worst_m = std::max(worst_m, TrackerOnTheWalk::error_m(f, along));
  }
  EXPECT_EQ(confirmed_at, 5u);  // the sixth frame confirms the first five
  EXPECT_EQ(tracked, 15u);      // every frame from it on
  EXPECT_LT(worst_m, 0.005);    // exact features
}

struct AfterBlackout {
  TrackedFrame frame;
  size_t tracked_after = 0;
  size_t held = 0;  ///< frames of a recovery held back to be confirmed
};

// Tracks from keyframe 16's place to 20's, then a second of frames without features, then
// `frames` + 1 frames from `along` on (1.2 m/s) seen out to `sight_m`.
AfterBlackout reappear(FarSide far, double along, double sight_m, int frames = 10,
                       const TrackingOptions& options = TrackingOptions()) {
  TrackerOnTheWalk t(far, options);
  for (int k = 0; k <= 16; ++k) t.track(16.0 + 0.25 * k);
  for (int k = 0; k < 10; ++k) EXPECT_NE(t.track(20.0, 0.01).state, TrackingState::kOk);
  AfterBlackout r;
  const auto count = [&](const TrackedFrame& f) {  // with the frames a confirmation releases
    r.tracked_after += f.state == TrackingState::kOk;
    for (const TrackedFrame& e : f.earlier) r.tracked_after += e.state == TrackingState::kOk;
    r.held += f.note == "recovery to be confirmed";
  };
  r.frame = t.track(along, sight_m);
  count(r.frame);
  for (int k = 1; k <= frames; ++k) count(t.track(along + 0.25 * k, sight_m));
  return r;
}

TEST(Tracker, AFarRelocalizationOnThinSupportIsRefused) {
  // After a second of blackout the camera shows the start's facade at the far side of the
  // circle, seen only out to 2.5 m: a pose verifies (~100 inliers), 5.6-8.3 m from where the
  // camera was last tracked, farther than it could have gone at 1.2 m/s, and the support is
  // below jump_min_inliers (150).
  const AfterBlackout far_look_alike = reappear(FarSide::kLookAlike, test::kAround / 2, 2.5);
  EXPECT_NE(far_look_alike.frame.state, TrackingState::kOk);
  EXPECT_EQ(far_look_alike.tracked_after, 0u);
  // The same thin view of a mapped place within reach (1.5 m on from the last pose): found
  // (111 inliers), confirmed, every frame posed.
  const AfterBlackout near = reappear(FarSide::kOwn, 23.0, 2.5);
  EXPECT_EQ(near.tracked_after, 11u);
}

TEST(Tracker, ALookAlikeRefusedAsAJumpStaysRefusedOnceInReach) {
  // The far look-alike above, seen on for four seconds: the reach from the last tracked
  // pose grows past where the look-alike puts the camera (4.1 m a second after the blackout,
  // 9.5 m four seconds after), while the wrong pose is refused again on every frame. Here
  // the local map's share after a recovery is relaxed (0.05 -> 0.03) so that the walk's
  // look-alike, which that share alone refuses (3.7-3.9 % of the local map), tracks on as a
  // real one did: refused as a jump on each of 27 frames, then accepted 13 m off once in
  // reach. Without the memory of the refused jump it is accepted here at frame 49 too; and
  // once relocalization finds nothing, the reference keyframe from the last pose converged
  // on the look-alike as well (frames 59-62, 5.6 m off), which now passes the same check.
  TrackingOptions lenient;
  lenient.min_recovery_inlier_ratio = 0.02;
  lenient.min_recovery_inliers = 30;
  const AfterBlackout look_alike =
      reappear(FarSide::kLookAlike, test::kAround / 2, 2.5, 40, lenient);
  EXPECT_EQ(look_alike.tracked_after, 0u);
  EXPECT_EQ(look_alike.held, 0u);  // not even held back: refused on every frame
}

TEST(Tracker, ARefusedJumpDoesNotBarTheTruePlaceWithinReach) {
  // A look-alike refused on the first frames after the blackout does not bar the place
  // where the camera truly is, within reach of the last pose and far from the look-alike's.
  TrackerOnTheWalk t(FarSide::kLookAlike);
  for (int k = 0; k <= 16; ++k) t.track(16.0 + 0.25 * k);
  for (int k = 0; k < 10; ++k) t.track(20.0, 0.01);
  EXPECT_NE(t.track(test::kAround / 2, 2.5).state, TrackingState::kOk);
  size_t tracked = 0;
  for (int k = 0; k <= 10; ++k) {
    const TrackedFrame f = t.track(22.0 + 0.25 * k, 2.5);
    tracked += f.state == TrackingState::kOk;
    for (const TrackedFrame& e : f.earlier) tracked += e.state == TrackingState::kOk;
  }
  EXPECT_EQ(tracked, 11u);
}

}  // namespace
}  // namespace cubemap_slam
