// Loop detection, verification and closing on a hand-built map. A walk once around a circle of
// radius 5 m between two walls of points (each with its own random descriptor), a keyframe
// every 0.49 m, the map drifting over the far side (4 % in scale, 1.5 deg in yaw and 0.33 m),
// then six keyframes past the start; from about 50 deg before it the camera sees the start's
// place again, through new map points, as a tracker that did not recognise it makes them. Variants
// put at the far side of the circle a look-alike of the start (its points turned half way round:
// the same facade elsewhere) or the start's words on other structure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <optional>
#include <random>
#include <unordered_map>

#include "cubemap/builtin_cameras.h"
#include "cubemap/similarity3.h"
#include "cubemap_slam/loop/loop_closer.h"
#include "cubemap_slam/loop/loop_detector.h"
#include "cubemap_slam/loop/loop_matching.h"
#include "cubemap_slam/mapping/local_mapper.h"
#include "cubemap_slam/place/keyframe_database.h"
#include "cubemap_slam/place/vocabulary_io.h"
#include "support/synthetic_views.h"

namespace cubemap_slam {
namespace {

using cubemap::Rigid3d;
using cubemap::Similarity3d;
using test::World;

enum class FarSide { kOwn, kLookAlike, kSameWordsOtherShape };

constexpr int kAround = 64;   // keyframes once around
constexpr int kRevisits = 6;  // keyframes past the start
constexpr int kKeyframes = kAround + kRevisits;
constexpr double kRadius = 5.0;
constexpr double kSightM = 4.5;  // how far a keyframe sees
constexpr int kReuse = 12;       // a point is tracked again up to this many keyframes later

double wrapped(double angle) { return std::remainder(angle, 2 * M_PI); }

// Points between walls 2.5-3.5 m and 6.5-7.5 m from the centre, 2 m above to 1 m below the
// camera (y down).
World walled_circle(FarSide far, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  World w;
  for (int i = 0; i < 1600; ++i) {
    const double r = (i % 2 ? 6.5 : 2.5) + unit(rng);
    const double phi = 2 * M_PI * unit(rng);
    const double y = -2.0 + 3.0 * unit(rng);
    w.points.emplace_back(r * std::cos(phi), y, r * std::sin(phi));
    w.descriptors.push_back(test::random_descriptor(rng));
  }
  if (far == FarSide::kOwn) return w;
  std::vector<size_t> near_start, far_side;
  for (size_t i = 0; i < w.points.size(); ++i) {
    const double phi = std::atan2(w.points[i].z(), w.points[i].x());
    if (std::abs(wrapped(phi)) < 0.9) near_start.push_back(i);
    if (std::abs(wrapped(phi - M_PI)) < 0.9) far_side.push_back(i);
  }
  if (far == FarSide::kSameWordsOtherShape) {
    for (size_t k = 0; k < std::min(near_start.size(), far_side.size()); ++k)
      w.descriptors[far_side[k]] = w.descriptors[near_start[k]];
    return w;
  }
  World look_alike;  // the far side's own points out, the start's turned by 180 deg in
  for (size_t i = 0; i < w.points.size(); ++i) {
    if (std::count(far_side.begin(), far_side.end(), i)) continue;
    look_alike.points.push_back(w.points[i]);
    look_alike.descriptors.push_back(w.descriptors[i]);
  }
  for (size_t i : near_start) {
    look_alike.points.emplace_back(-w.points[i].x(), w.points[i].y(), -w.points[i].z());
    look_alike.descriptors.push_back(w.descriptors[i]);
  }
  return look_alike;
}

const std::shared_ptr<const Vocabulary>& default_vocabulary() {
  static const auto v =
      std::make_shared<const Vocabulary>(read_vocabulary(CUBEMAP_DEFAULT_VOCABULARY));
  return v;
}

/// The walk, keyframe by keyframe, into a map and its database.
class CircleWalk {
 public:
  explicit CircleWalk(FarSide far = FarSide::kOwn)
      : rig(Rig::cube(cubemap::lafida_cam0_camera(), 400, 24)),
        database(*default_vocabulary()),
        world_(walled_circle(far, 5)) {}

  /// Keyframe i where the camera truly is; the revisits run 0.15 m outside the first round.
  static Rigid3d true_pose(int i) {
    const double theta = 2 * M_PI * i / kAround;
    const double r = kRadius + (i >= kAround ? 0.15 : 0.0);
    return test::camera_at(Eigen::Vector3d(r * std::cos(theta), 0, r * std::sin(theta)), -theta);
  }
  static Eigen::Vector3d true_centre(int i) { return true_pose(i).inverse().translation; }
  /// The map's world from the true world at keyframe i: the drift accumulated by then. It
  /// builds up over the far side of the circle (keyframes 24-40) and holds before and after,
  /// so that the map near the start and near the revisits is consistent in itself, as bundle
  /// adjustment leaves a map: 4 % in scale, 1.5 deg in yaw and 0.33 m by the end.
  static Similarity3d drift(int i) {
    const double x = std::clamp((i - 24) / 16.0, 0.0, 1.0), f = x * x * (3 - 2 * x);
    return Similarity3d(1.0 + 0.04 * f,
                        Eigen::Quaterniond(Eigen::AngleAxisd(0.026 * f, Eigen::Vector3d::UnitY())),
                        f * Eigen::Vector3d(0.25, 0.05, -0.2));
  }
  /// The first keyframe past half the circle that sees 30 points the start's keyframes (0-5)
  /// saw first: where the start's place comes into view again (-1 before).
  int first_revisit() const { return first_revisit_; }

  /// Adds the next keyframe: posed and with its points where the drifted map has them, its
  /// points those it tracked again (made up to kReuse keyframes before) or new ones.
  KeyFrameId add_next() {
    const int i = next_++;
    const Rigid3d truth = true_pose(i);
    const Similarity3d d = drift(i);
    std::vector<size_t> seen;
    const auto features = test::observe(rig, world_, truth, &seen, kSightM);
    size_t start_points = 0;  // seen first by the start's keyframes (0-5)
    const Rigid3d estimate = (Similarity3d(truth) * d.inverse()).rigid_pose();
    const KeyFrameId kf = map.add_keyframe(i, 0.5 * i, estimate, features);
    for (size_t k = 0; k < seen.size(); ++k) {
      const auto first = first_made_.emplace(seen[k], i).first;
      start_points += first->second <= 5 && i >= kAround / 2;
      const auto made = made_.find(seen[k]);
      if (made != made_.end() && i - made->second.second <= kReuse &&
          map.map_point(made->second.first)) {
        map.add_observation(made->second.first, kf, k);
        continue;
      }
      const MapPointId p = map.add_map_point(d * world_.points[seen[k]], kf);
      map.add_observation(p, kf, k);
      made_[seen[k]] = {p, i};
    }
    if (first_revisit_ < 0 && start_points >= 30) first_revisit_ = i;
    map.update_connections(kf);
    database.add_keyframe(kf, *features);
    return kf;
  }
  void add_all() {
    while (next_ < kKeyframes) add_next();
  }

  Rig rig;
  Map map;
  KeyframeDatabase database;

 private:
  World world_;
  int next_ = 0, first_revisit_ = -1;
  std::unordered_map<size_t, std::pair<MapPointId, int>> made_;  ///< world point -> (point, maker)
  std::unordered_map<size_t, int> first_made_;  ///< world point -> the keyframe that first saw it
};

/// RMS distance (m) of keyframes [0, last] from where they truly are.
double centre_rms(const Map& map, int last) {
  double sum = 0.0;
  for (int i = 0; i <= last; ++i)
    sum += (map.keyframe_pose(i)->inverse().translation - CircleWalk::true_centre(i)).squaredNorm();
  return std::sqrt(sum / (last + 1));
}

TEST(LoopDetector, ProposesTheStartOnceThreeRevisitsAgreeAndNothingBefore) {
  CircleWalk walk;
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

TEST(LoopDetector, NothingInASmallMapSoonAfterALoopOrWithoutEnoughConsistency) {
  CircleWalk walk;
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
  CircleWalk walk;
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
  CircleWalk walk;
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
  CircleWalk same_words(FarSide::kSameWordsOtherShape);
  same_words.add_all();
  EXPECT_EQ(rejection(same_words, kAround / 2, 0), "no Sim(3)");
}

TEST(LoopMatching, ALookAlikePlaceVerifiesButIsRefusedAsBeyondDrift) {
  CircleWalk walk(FarSide::kLookAlike);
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
    r.rms_before = centre_rms(walk.map, i);
    r.points_before = walk.map.num_map_points();
    closer.enqueue(kf);
    if (closer.stats().accepted > 0) {
      r.closed_at = i;
      break;
    }
  }
  closer.finish();
  r.stats = closer.stats();
  if (r.closed_at >= 0) r.rms_after = centre_rms(walk.map, r.closed_at);
  return r;
}

TEST(LoopCloser, ClosesTheLoopOnceAndPullsTheDriftBack) {
  CircleWalk walk;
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

TEST(LoopCloser, ALookAlikePlaceIsRefusedAndTheRealLoopStillCloses) {
  CircleWalk walk(FarSide::kLookAlike);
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

}  // namespace
}  // namespace cubemap_slam
