// Loop detection, verification and closing on the hand-built circle walk
// (support/circle_walk.h): the start seen again after a drifting round, a look-alike of the
// start across the circle, the start's words on other structure.
#include <gtest/gtest.h>

#include <iostream>
#include <opencv2/core.hpp>
#include <optional>

#include "cubemap/similarity3.h"
#include "cubemap_slam/loop/loop_closer.h"
#include "cubemap_slam/loop/loop_correction.h"
#include "cubemap_slam/loop/loop_detector.h"
#include "cubemap_slam/loop/loop_matching.h"
#include "cubemap_slam/loop/way_from.h"
#include "cubemap_slam/mapping/local_mapper.h"
#include "cubemap_slam/place/keyframe_database.h"
#include "support/circle_walk.h"
#include "test_support/sanitizers.h"

namespace cubemap_slam {
namespace {

using cubemap::Rigid3d;
using cubemap::Similarity3d;
using test::CircleWalk;
using test::default_vocabulary;
using test::FarSide;
using test::kAround;
using test::kKeyframes;
using test::kRelocalizedAt;
using test::Revisit;

TEST(LoopDetector, ProposesTheStartOnceThreeRevisitsAgreeAndNothingBefore) {
  CircleWalk walk(default_vocabulary());
  LoopDetector detector(walk.map, walk.database);
  std::optional<int> first;
  std::vector<KeyFrameId> candidates;
  for (int i = 0; i < kKeyframes; ++i) {
    const KeyFrameId kf = walk.add_next();
    const LoopDetection d = detector.detect(kf, std::nullopt);
    if (!first && !d.candidates.empty()) first = i, candidates = d.candidates;
  }
  ASSERT_TRUE(first.has_value());
  std::cout << "the start in view again from keyframe " << walk.first_revisit()
            << ", proposed at keyframe " << *first << ": " << candidates.front() << "\n";
  // Not before three keyframes in a row see the start again (here from keyframe 46, across
  // the inner wall), and at the latest on the third revisit (here at 55: 51 deg before it).
  EXPECT_GE(*first, walk.first_revisit() + 2);
  EXPECT_LE(*first, kAround + 2);
  ASSERT_FALSE(candidates.empty());
  EXPECT_LE(candidates.front(), 8u);  // the start's place (keyframes 0-5 see it)
}

// A loop closing thread behind tracking sees keyframes newer than the one it examines: it
// proposes no newer keyframe (the newer side of a revisit finds the older one when its turn
// comes), and its bar, the keyframe's worst older neighbour, is not lowered by newer
// neighbours that see further on: the same loop as in step.
TEST(LoopDetector, BehindTrackingProposesTheLoopItProposesInStep) {
  CircleWalk in_step(default_vocabulary()), behind(default_vocabulary());
  behind.add_all();
  LoopDetector step_detector(in_step.map, in_step.database),
      behind_detector(behind.map, behind.database);
  int first_in_step = -1, first_behind = -1, same = 0, newer = 0;
  KeyFrameId candidate_in_step = 0, candidate_behind = 0;
  for (int i = 0; i < kKeyframes; ++i) {
    const KeyFrameId kf = in_step.add_next();
    const LoopDetection a = step_detector.detect(kf, std::nullopt);
    const LoopDetection b = behind_detector.detect(kf, std::nullopt);
    if (first_in_step < 0 && !a.candidates.empty())
      first_in_step = i, candidate_in_step = a.candidates.front();
    if (first_behind < 0 && !b.candidates.empty())
      first_behind = i, candidate_behind = b.candidates.front();
    same += a.candidates == b.candidates;
    for (KeyFrameId c : b.candidates) newer += c > kf;
  }
  std::cout << "proposed in step at keyframe " << first_in_step << " (" << candidate_in_step
            << "), behind at " << first_behind << " (" << candidate_behind
            << "); the same candidates for " << same << " of " << kKeyframes << " keyframes\n";
  // (Measured before the rule: 17 newer candidates, the loop proposed at keyframe 3 with 67,
  // 47 of 70 keyframes the same.)
  EXPECT_EQ(newer, 0);
  ASSERT_GE(first_in_step, 0);
  EXPECT_EQ(first_behind, first_in_step);
  EXPECT_EQ(candidate_behind, candidate_in_step);
  EXPECT_EQ(same, kKeyframes);
}

TEST(LoopDetector, NothingInASmallMapSoonAfterALoopOrWithoutEnoughConsistency) {
  CircleWalk walk(default_vocabulary());
  LoopDetectionOptions small_map, consistent;
  small_map.min_map_keyframes = kKeyframes + 1;
  consistent.min_consistency = 20;  // more keyframes in a row than see the start again
  LoopDetector big_enough(walk.map, walk.database), too_small(walk.map, walk.database, small_map),
      after_loop(walk.map, walk.database), too_few(walk.map, walk.database, consistent);
  size_t proposed = 0;
  int first = -1;
  for (int i = 0; i < kKeyframes; ++i) {
    const KeyFrameId kf = walk.add_next();
    const bool found = !big_enough.detect(kf, std::nullopt).candidates.empty();
    proposed += found;
    if (found && first < 0) first = i;
    EXPECT_TRUE(too_small.detect(kf, std::nullopt).candidates.empty()) << i;
    // A loop closed at keyframe 60: the ten keyframes after it look for none.
    const bool after = !after_loop.detect(kf, KeyFrameId{60}).candidates.empty();
    EXPECT_TRUE(!after || i >= 70) << i;
    EXPECT_TRUE(too_few.detect(kf, std::nullopt).candidates.empty()) << i;
  }
  // Without the limits the same walk proposes the loop on every keyframe from the first.
  ASSERT_GE(first, 0);
  EXPECT_EQ(proposed, static_cast<size_t>(kKeyframes - first));
}

TEST(LoopMatching, VerifiesTheRevisitAndMeasuresTheDrift) {
  CircleWalk walk(default_vocabulary());
  walk.add_all();
  const int kf = kAround + 2, loop_kf = 2;  // the same place, 0.15 m apart
  const LoopMatchAttempt attempt =
      match_loop(walk.map, walk.database, walk.rig, kf, {loop_kf}, FeatureNoise());
  ASSERT_TRUE(attempt.match.has_value());
  const LoopMatch& m = *attempt.match;
  EXPECT_EQ(m.keyframe, KeyFrameId{kf});
  EXPECT_EQ(m.loop_keyframe, KeyFrameId{loop_kf});
  std::cout << m.bow_matches << " word matches, " << m.ransac_inliers << " RANSAC inliers, "
            << m.refined_inliers << " refined, " << m.inliers << " loop points; scale "
            << m.keyframe_from_loop_keyframe.scale << ", correction " << 100 * m.correction_ratio
            << " % of the way\n";
  EXPECT_GE(m.inliers, 200u);  // (measured: 345 of 345 word matches)
  // Between the two cameras in the map's units: the drift's scale at each, the true motion.
  const Similarity3d d = CircleWalk::drift(kf), d0 = CircleWalk::drift(loop_kf);
  const Rigid3d motion = CircleWalk::true_pose(kf) * CircleWalk::true_pose(loop_kf).inverse();
  EXPECT_NEAR(m.keyframe_from_loop_keyframe.scale, d.scale / d0.scale, 0.005);
  EXPECT_LT(m.keyframe_from_loop_keyframe.rotation.angularDistance(motion.rotation), 0.003);
  // Where the keyframe is in the loop keyframe's (less drifted) world: its true centre there.
  const Eigen::Vector3d corrected = m.corrected_cam_from_world.inverse().translation;
  EXPECT_LT((corrected - d0 * CircleWalk::true_centre(kf)).norm(), 0.03);
  // The drift moved it by 0.6 m of the 31 m walk (measured: 1.84 %).
  EXPECT_NEAR(m.correction_ratio, 0.0184, 0.004);
  // Its three best covisible keyframes see the loop side from where the loop puts them.
  ASSERT_EQ(m.neighbour_matches.size(), 3u);
  EXPECT_EQ(m.verified_neighbours, 3u);
  for (size_t n : m.neighbour_matches) EXPECT_GE(n, 100u);  // (measured: 354, 301, 357)
}

// match_loop's one rejection for a candidate; "" when it was accepted.
std::string rejection(const CircleWalk& walk, int kf, KeyFrameId candidate,
                      const LoopMatchOptions& options = {}) {
  const LoopMatchAttempt a =
      match_loop(walk.map, walk.database, walk.rig, kf, {candidate}, FeatureNoise(), options);
  EXPECT_EQ(a.tried, 1u);
  if (a.match) return "";
  EXPECT_EQ(a.rejections.size(), 1u);
  return a.rejections.empty() ? "none" : a.rejections.begin()->first;
}

TEST(LoopMatching, EachReasonToRejectACandidate) {
  CircleWalk walk(default_vocabulary());
  walk.add_all();
  EXPECT_EQ(rejection(walk, kAround + 2, 2), "");
  EXPECT_EQ(rejection(walk, kAround + 2, 34), "few word matches");  // the far side
  EXPECT_EQ(rejection(walk, kAround + 2, 999), "gone");
  LoopMatchOptions demanding;
  demanding.min_inliers = 100000;
  EXPECT_EQ(rejection(walk, kAround + 2, 2, demanding), "few loop points");
  LoopMatchOptions strict_drift;
  strict_drift.max_correction_ratio = 0.001;  // the real drift is ~1 % of the way
  EXPECT_EQ(rejection(walk, kAround + 2, 2, strict_drift), "beyond drift");

  // The start's words on the far side's own structure: words match, no similarity explains them.
  CircleWalk same_words(default_vocabulary(), FarSide::kSameWordsOtherShape);
  same_words.add_all();
  EXPECT_EQ(rejection(same_words, kAround / 2, 0), "no Sim(3)");
}

TEST(LoopMatching, ALoopItsKeyframesNeighboursDoNotSeeIsRefused) {
  // The revisit's keyframe matches the start as before, but the map around it is bent: its
  // neighbours sit 0.5 m aside of where they were relative to it. The loop holds in the
  // keyframe's own view only; from where it puts the neighbours they find nothing of it.
  CircleWalk walk(default_vocabulary());
  walk.add_all();
  const int kf = kAround + 2;
  const std::vector<KeyFrameId> neighbours = walk.map.best_covisible(kf, 10);
  for (KeyFrameId n : neighbours) {
    const auto k = walk.map.keyframe(n);
    Rigid3d aside;
    aside.translation = Eigen::Vector3d(0.5, 0.0, 0.0);
    walk.map.set_keyframe_pose(n, aside * k->cam_from_world);
  }
  const LoopMatchAttempt a = match_loop(walk.map, walk.database, walk.rig, kf, {2}, FeatureNoise());
  EXPECT_FALSE(a.match.has_value());
  EXPECT_EQ(a.rejections.count("not seen from neighbours"), 1u);
  // Without the check the keyframe's own view accepts it.
  LoopMatchOptions own_view_only;
  own_view_only.verify_keyframes = 0;
  const LoopMatchAttempt b =
      match_loop(walk.map, walk.database, walk.rig, kf, {2}, FeatureNoise(), own_view_only);
  ASSERT_TRUE(b.match.has_value());
  std::cout << "own view only: " << b.match->inliers << " loop points\n";
  EXPECT_GE(b.match->inliers, 200u);  // (measured: 345, as unbent)
}

TEST(LoopMatching, ALookAlikePlaceVerifiesButIsRefusedAsBeyondDrift) {
  CircleWalk walk(default_vocabulary(), FarSide::kLookAlike);
  walk.add_all();
  // Keyframe 32 at the far side sees the start's facade as keyframe 0 saw it: the similarity
  // between them verifies, and would move keyframe 32 by 10 m across the circle, half of the
  // 16 m way from keyframe 0 around it.
  const LoopMatchAttempt a =
      match_loop(walk.map, walk.database, walk.rig, kAround / 2, {0}, FeatureNoise());
  EXPECT_FALSE(a.match.has_value());
  EXPECT_EQ(a.rejections.count("beyond drift"), 1u);
  LoopMatchOptions no_drift_bound;
  no_drift_bound.max_correction_ratio = 1e9;
  const LoopMatchAttempt unbounded = match_loop(walk.map, walk.database, walk.rig, kAround / 2, {0},
                                                FeatureNoise(), no_drift_bound);
  ASSERT_TRUE(unbounded.match.has_value()) << "the look-alike should pass every other test";
  std::cout << "the look-alike: " << unbounded.match->inliers << " loop points, correction "
            << 100 * unbounded.match->correction_ratio << " % of the way\n";

  EXPECT_GT(unbounded.match->correction_ratio, 0.4);
}

struct ClosedWalk {
  LoopClosingStats stats;
  double rms_before = 0.0, rms_after = 0.0;  ///< of the keyframes up to the loop
  double aligned_rms_before = 0.0;           ///< the same after a similarity alignment
  size_t points_before = 0;                  ///< in the map, before the loop closed
  int closed_at = -1;
};

// Runs the walk through a synchronous loop closer until it closes a loop (or the walk ends).
ClosedWalk close_the_walk(CircleWalk& walk) {
  LocalMapper mapper(walk.map, walk.rig);
  LoopCloser closer(walk.map, walk.rig, walk.database, mapper);
  ClosedWalk r;
  for (int i = 0; i < kKeyframes; ++i) {
    const KeyFrameId kf = walk.add_next();
    r.rms_before = test::centre_rms(walk.map, i);
    if (i >= 2) r.aligned_rms_before = test::aligned_centre_rms(walk.map, i);
    r.points_before = walk.map.num_map_points();
    closer.enqueue(kf);
    if (closer.stats().accepted > 0) {
      r.closed_at = i;
      break;
    }
  }
  closer.finish();
  r.stats = closer.stats();
  if (r.closed_at >= 0) r.rms_after = test::centre_rms(walk.map, r.closed_at);
  return r;
}

TEST(LoopCloser, ClosesTheLoopOnceAndPullsTheDriftBack) {
  CircleWalk walk(default_vocabulary());
  const ClosedWalk r = close_the_walk(walk);
  ASSERT_EQ(r.stats.accepted, 1u);
  std::cout << "closed at keyframe " << r.closed_at << " with " << r.stats.loops[0].loop_keyframe
            << ", " << r.stats.loops[0].inliers << " inliers, scale " << r.stats.loops[0].scale
            << "; keyframes " << r.rms_before << " m RMS from the truth before, " << r.rms_after
            << " m after; points " << r.points_before << " -> " << walk.map.num_map_points()
            << "\n";
  EXPECT_GE(r.closed_at, walk.first_revisit() + 2);  // (measured: 55)
  EXPECT_LE(r.closed_at, kAround + 2);
  ASSERT_EQ(r.stats.loops.size(), 1u);
  EXPECT_LE(r.stats.loops[0].loop_keyframe, 8u);
  EXPECT_NEAR(r.stats.loops[0].scale, CircleWalk::drift(r.closed_at).scale, 0.01);
  EXPECT_EQ(r.stats.global_bundle_adjustments, 1u);
  // Drift 0.22 m RMS over the walk before; the loop, its essential graph and the global BA
  // put the keyframes back to 0.028 m RMS (measured).
  EXPECT_GT(r.rms_before, 0.15);
  EXPECT_LT(r.rms_after, 0.05) << "before: " << r.rms_before;
  EXPECT_TRUE(walk.map.has_loop_edges(r.closed_at));
  // The revisits' duplicates of the start's points were fused into the old ones.
  EXPECT_LT(walk.map.num_map_points(), r.points_before);
}

// Tracking joined the revisit to the start before a loop closed it: a quarter of what the
// revisit sees of the start's place it tracked as the start's own points, the rest it made
// anew. The start's keyframes are then the revisit's covisible neighbours, which loop
// detection otherwise leaves out; far apart along the way, they are a revisit still to close.
TEST(LoopCloser, ClosesARevisitTrackingJoinedToTheStart) {
  CircleWalk walk(default_vocabulary(), FarSide::kOwn, Revisit::kJoinedByTracking);
  const ClosedWalk r = close_the_walk(walk);
  ASSERT_EQ(r.stats.accepted, 1u) << "no loop closed";
  std::cout << "closed at keyframe " << r.closed_at << " with " << r.stats.loops[0].loop_keyframe
            << ", " << r.stats.loops[0].inliers << " inliers; keyframes " << r.rms_before
            << " m RMS from the truth before, " << r.rms_after << " m after\n";
  // Measured: closed at keyframe 55 with 0, as the walk that is not joined; 0.22 m RMS
  // before, 0.027 m after. (Before the join rule the start's keyframes were left out as
  // covisible, and a loop closed between keyframes 57 and 46 instead.)
  EXPECT_LE(r.closed_at, kAround + 2);
  EXPECT_LE(r.stats.loops[0].loop_keyframe, 8u);
  EXPECT_GT(r.rms_before, 0.15);
  EXPECT_LT(r.rms_after, 0.05) << "before: " << r.rms_before;
}

TEST(WayFrom, TellsARevisitFromNeighboursOnTheWay) {
  CircleWalk walk(default_vocabulary(), FarSide::kOwn, Revisit::kJoinedByTracking);
  walk.add_all();
  const std::vector<KeyframeNode> nodes = walk.map.pose_graph();
  const WayFrom from_start(nodes, 0), from_revisit(nodes, kAround + 2), from_far(nodes, 30);
  // Once round the 5 m circle, 31.4 m, in the drifted map (4 % larger over the far side).
  std::cout << "the way once round: " << from_start.to(kAround) << " m\n";
  EXPECT_NEAR(from_start.to(kAround), 2 * M_PI * 5.0 * 1.02, 0.7);
  EXPECT_DOUBLE_EQ(from_revisit.to(0), from_start.to(kAround + 2));
  EXPECT_EQ(from_start.to(0), 0.0);
  EXPECT_TRUE(std::isinf(from_start.to(999)));
  // The revisit and the start share points: covisible, and a revisit.
  const auto covisible = walk.map.best_covisible(kAround + 2, 1000);
  EXPECT_TRUE(std::count(covisible.begin(), covisible.end(), KeyFrameId{2}));
  EXPECT_TRUE(from_revisit.joins_a_revisit(2));
  // Neighbours on the way, even twelve keyframes (5.9 m, 68 deg of the circle) apart.
  EXPECT_FALSE(from_far.joins_a_revisit(31));
  EXPECT_FALSE(from_far.joins_a_revisit(42));
  EXPECT_FALSE(from_far.joins_a_revisit(30));
  EXPECT_FALSE(from_far.joins_a_revisit(999));
  // A loop closed between the revisit and the start is a way across: no longer a revisit.
  walk.map.add_loop_edge(kAround + 2, 2);
  const WayFrom after_loop(walk.map.pose_graph(), kAround + 2);
  EXPECT_LT(after_loop.to(2), 2.0);  // (measured: 0.68 m, the drift between them)
  EXPECT_FALSE(after_loop.joins_a_revisit(2));
}

// Tracking was lost on the revisit and relocalized against the start: the keyframes after
// it are in the first visit's world, the keyframes before the loss in the drifted one. The
// way goes on from the keyframe relocalized against, so the keyframe before the loss is the
// way round from the keyframe after it, not the 0.5 m between them.
TEST(WayFrom, GoesOnFromTheKeyframeRelocalizedAgainst) {
  CircleWalk walk(default_vocabulary(), FarSide::kOwn, Revisit::kRelocalized);
  walk.add_all();
  const std::vector<KeyframeNode> nodes = walk.map.pose_graph();
  const WayFrom from_relocalized(nodes, kRelocalizedAt);
  std::cout << "from the relocalized keyframe: " << from_relocalized.to(2) << " m to keyframe 2, "
            << from_relocalized.to(kRelocalizedAt - 1) << " m to the one before the loss\n";
  // Measured: 7.1 m (straight to keyframe 2) and 31.0 m (on round the circle).
  EXPECT_NEAR(from_relocalized.to(2),
              (CircleWalk::true_centre(kRelocalizedAt) - CircleWalk::true_centre(2)).norm(), 1e-9);
  EXPECT_GT(from_relocalized.to(kRelocalizedAt - 1), 25.0);
  EXPECT_TRUE(from_relocalized.joins_a_revisit(kRelocalizedAt - 1));
  EXPECT_FALSE(from_relocalized.joins_a_revisit(3));
  EXPECT_NEAR(
      from_relocalized.to(kRelocalizedAt + 1),
      (CircleWalk::true_centre(kRelocalizedAt + 1) - CircleWalk::true_centre(kRelocalizedAt))
          .norm(),
      1e-9);
}

TEST(LoopDetector, ProposesTheKeyframeBeforeTheLossAfterARelocalizationOnTheRevisit) {
  CircleWalk walk(default_vocabulary(), FarSide::kOwn, Revisit::kRelocalized);
  LoopDetector detector(walk.map, walk.database);
  LoopDetection at_relocalization;
  size_t after_relocalization = 0;
  for (int i = 0; i < kKeyframes; ++i) {
    const KeyFrameId kf = walk.add_next();
    const LoopDetection d = detector.detect(kf, std::nullopt);
    if (i == kRelocalizedAt) at_relocalization = d;
    after_relocalization += d.after_relocalization;
  }
  ASSERT_FALSE(at_relocalization.candidates.empty());
  EXPECT_EQ(at_relocalization.candidates.front(), KeyFrameId{kRelocalizedAt - 1});
  EXPECT_TRUE(at_relocalization.after_relocalization);
  EXPECT_EQ(after_relocalization, 1u);  // only the first keyframe after it
}

// The loop the relocalization found: between the keyframes after it and before the loss,
// closed with the drift of the way round.
TEST(LoopCloser, ClosesTheLoopARelocalizationOnTheRevisitFound) {
  CircleWalk walk(default_vocabulary(), FarSide::kOwn, Revisit::kRelocalized);
  const ClosedWalk r = close_the_walk(walk);
  ASSERT_EQ(r.stats.accepted, 1u) << "no loop closed";
  const double before = test::aligned_centre_rms(walk.map, r.closed_at);
  std::cout << "closed at keyframe " << r.closed_at << " with " << r.stats.loops[0].loop_keyframe
            << ", " << r.stats.loops[0].inliers << " inliers, scale " << r.stats.loops[0].scale
            << "; keyframes " << r.aligned_rms_before << " m RMS from the truth (aligned) before, "
            << before << " m after\n";
  EXPECT_EQ(r.closed_at, kRelocalizedAt);
  EXPECT_EQ(r.stats.loops[0].loop_keyframe, KeyFrameId{kRelocalizedAt - 1});
  EXPECT_NEAR(r.stats.loops[0].scale, 1.0 / CircleWalk::drift(kRelocalizedAt - 1).scale, 0.01);
  EXPECT_GT(r.aligned_rms_before, 0.1);
  EXPECT_LT(before, 0.05);
}

TEST(LoopCloser, ALookAlikePlaceIsRefusedAndTheRealLoopStillCloses) {
  CircleWalk walk(default_vocabulary(), FarSide::kLookAlike);
  const ClosedWalk r = close_the_walk(walk);
  ASSERT_EQ(r.stats.rejections.count("beyond drift"), 1u);  // the look-alike was proposed
  ASSERT_EQ(r.stats.accepted, 1u);
  EXPECT_GE(r.closed_at, kAround);
  EXPECT_LE(r.stats.loops[0].loop_keyframe, 8u);  // the start, not its look-alike
  std::cout << "closed at keyframe " << r.closed_at << " with " << r.stats.loops[0].loop_keyframe
            << " after " << r.stats.rejections.at("beyond drift")
            << " look-alike candidates refused; keyframes " << r.rms_before << " m RMS before, "
            << r.rms_after << " m after\n";
  EXPECT_LT(r.rms_after, 0.05) << "before: " << r.rms_before;
}

// A keyframe tracking made after the loop's keyframe, not yet connected by mapping, moves
// with the loop's correction: the frames tracked on it after the correction are in the
// corrected world, and would be moved twice if it were corrected later.
TEST(LoopCorrection, AKeyframeNewerThanTheLoopsMovesWithIt) {
  CircleWalk walk(default_vocabulary());
  const int kf = kAround + 2, loop_kf = 2;
  for (int i = 0; i <= kf; ++i) walk.add_next();
  const KeyFrameId waiting = walk.add_next(false);
  const LoopMatchAttempt attempt =
      match_loop(walk.map, walk.database, walk.rig, kf, {loop_kf}, FeatureNoise());
  ASSERT_TRUE(attempt.match.has_value());
  const auto centre = [&](KeyFrameId id) {
    return Eigen::Vector3d(walk.map.keyframe_pose(id)->inverse().translation);
  };
  const double error_before = (centre(waiting) - CircleWalk::true_centre(kf + 1)).norm();
  const Rigid3d relative_before =
      *walk.map.keyframe_pose(waiting) * walk.map.keyframe_pose(kf)->inverse();
  correct_loop(walk.map, walk.rig, *attempt.match);
  const double error_after = (centre(waiting) - CircleWalk::true_centre(kf + 1)).norm();
  const double neighbour_error = (centre(kf) - CircleWalk::true_centre(kf)).norm();
  std::cout << "the waiting keyframe: " << error_before << " m from the truth before, "
            << error_after << " m after; the loop's keyframe " << neighbour_error << " m\n";
  // Drifted 0.56 m before; after, as near the truth as the loop's keyframe (measured: 0.0011 m
  // and 0.0007 m; left behind, it stayed 0.56 m off).
  EXPECT_GT(error_before, 0.4);
  EXPECT_LT(error_after, 0.0033);
  EXPECT_LT(neighbour_error, 0.0021);
  // Rigidly with the loop's keyframe, up to the correction's scale (measured: the relative
  // rotation changed by 0.00009 rad).
  const Rigid3d relative_after =
      *walk.map.keyframe_pose(waiting) * walk.map.keyframe_pose(kf)->inverse();
  const double turned = relative_after.rotation.angularDistance(relative_before.rotation);
  std::cout << "relative rotation changed by " << turned << " rad\n";
  EXPECT_LT(turned, 0.00027);
}

// The loop closer spreads the correction with tracking going on: a keyframe tracking makes
// between the group's move and the essential graph's result follows the correction with the
// keyframe it was made from, and the others end where closing the loop at once puts them.
TEST(LoopCorrection, InTwoPartsWithAKeyframeAddedBetweenMatchesTheWholeCorrection) {
  const int kf = kAround + 2, loop_kf = 2;
  CircleWalk whole(default_vocabulary()), parts(default_vocabulary());
  for (int i = 0; i <= kf; ++i) whole.add_next(), parts.add_next();
  const LoopMatchAttempt whole_match =
      match_loop(whole.map, whole.database, whole.rig, kf, {loop_kf}, FeatureNoise());
  const LoopMatchAttempt parts_match =
      match_loop(parts.map, parts.database, parts.rig, kf, {loop_kf}, FeatureNoise());
  ASSERT_TRUE(whole_match.match && parts_match.match);
  const LoopCorrectionStats whole_stats = correct_loop(whole.map, whole.rig, *whole_match.match);
  LoopCorrectionStats stats;
  std::optional<PendingLoopGraph> pending =
      correct_loop_group(parts.map, parts.rig, *parts_match.match, {}, &stats);
  ASSERT_TRUE(pending.has_value());
  const KeyFrameId added = parts.add_next();  // tracking meanwhile, in the moved group
  const std::optional<KeyFrameId> parent = parts.map.keyframe(added)->parent;
  ASSERT_TRUE(parent.has_value());
  const Rigid3d added_relative =
      *parts.map.keyframe_pose(added) * parts.map.keyframe_pose(*parent)->inverse();
  const std::optional<MapCorrection> spread = spread_loop_correction(*pending, {}, &stats);
  ASSERT_TRUE(spread.has_value());
  parts.map.apply_correction(*spread);
  EXPECT_TRUE(stats.applied && stats.graph_success && whole_stats.graph_success);
  EXPECT_EQ(stats.corrected_keyframes, whole_stats.corrected_keyframes);
  double largest = 0.0;
  for (KeyFrameId id = 0; id <= static_cast<KeyFrameId>(kf); ++id)
    largest = std::max(largest, (parts.map.keyframe_pose(id)->inverse().translation -
                                 whole.map.keyframe_pose(id)->inverse().translation)
                                    .norm());
  EXPECT_LT(largest, 1e-9);  // the same graph, the same solve
  // Rigidly with the keyframe it hangs from (its spanning-tree parent), up to the scale.
  const Rigid3d added_relative_after =
      *parts.map.keyframe_pose(added) * parts.map.keyframe_pose(*parent)->inverse();
  EXPECT_LT(added_relative_after.rotation.angularDistance(added_relative.rotation), 1e-9);
}

// Mapping may cull the loop keyframe after the loop was verified and before the correction
// pauses it: nothing moves, and the loop closer does not count it as closed (it reported
// such a loop as closed with its frame 0, uncorrected).
TEST(LoopCorrection, ALoopWhoseKeyframeWasCulledMeanwhileMovesNothing) {
  CircleWalk walk(default_vocabulary());
  const int kf = kAround + 2, loop_kf = 2;
  for (int i = 0; i <= kf; ++i) walk.add_next();
  const LoopMatchAttempt attempt =
      match_loop(walk.map, walk.database, walk.rig, kf, {loop_kf}, FeatureNoise());
  ASSERT_TRUE(attempt.match.has_value());
  const Rigid3d before = *walk.map.keyframe_pose(kf);
  walk.map.remove_keyframe(loop_kf);
  const LoopCorrectionStats stats = correct_loop(walk.map, walk.rig, *attempt.match);
  EXPECT_FALSE(stats.applied);
  EXPECT_EQ(stats.corrected_keyframes, 0u);
  EXPECT_EQ(walk.map.keyframe_pose(kf)->translation, before.translation);
  EXPECT_FALSE(walk.map.has_loop_edges(kf));
  // With the loop keyframe there, it applies.
  CircleWalk again(default_vocabulary());
  for (int i = 0; i <= kf; ++i) again.add_next();
  const LoopMatchAttempt second =
      match_loop(again.map, again.database, again.rig, kf, {loop_kf}, FeatureNoise());
  ASSERT_TRUE(second.match.has_value());
  EXPECT_TRUE(correct_loop(again.map, again.rig, *second.match).applied);
}

// Loop closing in its own thread and its global BA in another, the mapping thread started
// (loop correction pauses it), while this thread adds the walk's keyframes as tracking would:
// the loop closes as in the synchronous run. The ThreadSanitizer build's test of the loop
// closing threads (scripts/tsan.sh): seconds, where a rendered loop takes many minutes there.
TEST(LoopCloser, InItsOwnThreadWhileKeyframesKeepComing) {
#if defined(CUBEMAP_THREAD_SANITIZER)
  cv::setNumThreads(0);  // OpenCV on the calling thread: its TBB pool is not instrumented
#endif
  CircleWalk walk(default_vocabulary());
  LocalMapper mapper(walk.map, walk.rig);
  LoopCloser closer(walk.map, walk.rig, walk.database, mapper);
  mapper.start();
  closer.start();
  for (int i = 0; i < kKeyframes; ++i) closer.enqueue(walk.add_next());
  closer.finish();
  mapper.finish();
  const LoopClosingStats stats = closer.stats();
  ASSERT_GE(stats.accepted, 1u);
  EXPECT_LE(stats.loops[0].loop_keyframe, 8u);
  EXPECT_GE(stats.loops[0].keyframe, static_cast<KeyFrameId>(walk.first_revisit() + 2));
  EXPECT_GE(stats.global_bundle_adjustments, 1u);
  // When this thread runs far behind (a busy machine), the revisit's last keyframes may close
  // a second loop with the first pass, in the corrected map: a true one, which moves the map
  // as a whole and leaves its shape (measured: keyframe 68 with 16 or 69 with 17, in 5 of 15
  // runs beside three busy loops, 0.007-0.034 m and 0.0016-0.0031 rad from the truth's
  // relative pose, map units against metres: the corrected map's frame is not the truth's).
  EXPECT_LE(stats.accepted, 2u);
  for (const ClosedLoop& l : stats.loops) {
    const Rigid3d truth = CircleWalk::true_pose(static_cast<int>(l.keyframe)) *
                          CircleWalk::true_pose(static_cast<int>(l.loop_keyframe)).inverse();
    const double off_m = (l.keyframe_from_loop_keyframe.translation - truth.translation).norm();
    const double off_rad = l.keyframe_from_loop_keyframe.rotation.angularDistance(truth.rotation);
    std::cout << "loop " << l.keyframe << " with " << l.loop_keyframe << ": " << off_m << " m and "
              << off_rad << " rad from the truth's relative pose\n";
    if (&l != &stats.loops.front()) {
      EXPECT_LT(off_m, 0.1);
      EXPECT_LT(off_rad, 0.01);
    }
  }
  // The keyframes up to the loop, as in the synchronous run (measured: 0.010-0.029 m with one
  // loop; 0.046-0.073 m with a second, which moved the whole map) and their shape (after a
  // similarity alignment: 1e-10 to 3.7e-4 m in 58 runs, with one loop or two, and 1.4e-3 m
  // once, in a loaded CI run under ThreadSanitizer).
  const int up_to = static_cast<int>(stats.loops[0].keyframe);
  const double rms = test::centre_rms(walk.map, up_to);
  const double aligned = test::aligned_centre_rms(walk.map, up_to);
  std::cout << "closed at keyframe " << up_to << "; keyframes up to it " << rms
            << " m RMS from the truth, " << aligned << " m after a similarity alignment\n";
  if (stats.accepted == 1) {
    EXPECT_LT(rms, 0.05);
  }
  EXPECT_LT(aligned, 0.004);
}

}  // namespace
}  // namespace cubemap_slam
