#pragma once
// A hand-built map for the units of tracking and loop closing: a walk once around a circle of
// radius 5 m between two walls of points (each with its own random descriptor), a keyframe
// every 0.49 m, the map drifting over the far side (4 % in scale, 1.5 deg in yaw and 0.33 m),
// then six keyframes past the start; from about 50 deg before it the camera sees the start's
// place again, through new map points, as a tracker that did not recognise it makes them.
// Variants put at the far side a look-alike of the start (its points turned half way round:
// the same facade elsewhere) or the start's words on other structure.
#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <utility>

#include "cubemap/similarity3.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/place/keyframe_database.h"
#include "cubemap_slam/rig.h"
#include "synthetic_views.h"

namespace cubemap_slam::test {

enum class FarSide { kOwn, kLookAlike, kSameWordsOtherShape };
/// Whether the revisit sees the start through new points only, or also, from kJoinedFrom
/// on, for a quarter of them, through the start's own points: as tracking joins a revisit
/// to the first visit before a loop closes it (the start's keyframes become covisible with
/// the revisit's); or whether tracking was lost before kRelocalizedAt and relocalized there
/// against keyframe 2: from then on the keyframes are where they truly are (the first
/// visit's world) and track the start's points, as after a relocalization.
enum class Revisit { kNewPoints, kJoinedByTracking, kRelocalized };

inline constexpr int kAround = 64;   ///< keyframes once around
inline constexpr int kRevisits = 6;  ///< keyframes past the start
inline constexpr int kKeyframes = kAround + kRevisits;
inline constexpr double kRadius = 5.0;
inline constexpr double kSightM = 4.5;  ///< how far a keyframe sees
inline constexpr int kReuse = 12;  ///< a point is tracked again up to this many keyframes later
/// Where tracking joins the revisit to the start: 3.9 m (8 keyframes) before it, the way
/// round 7.7 times that.
inline constexpr int kJoinedFrom = 54;
/// Where a Revisit::kRelocalized walk relocalizes: 2.0 m (4 keyframes) after the start's
/// place came into view again, before a loop closes by words.
inline constexpr int kRelocalizedAt = 50;
/// Keyframes 0-24 come before the drift: up to there the map's frame is the true one.
inline constexpr int kUndrifted = 25;

/// The walls' points, with the far side as `far` says.
World walled_circle(FarSide far, unsigned seed);

/// A camera on the walk's circle, `along` keyframe spacings (0.49 m) from the start and
/// `outward` metres outside it, looking along the way.
cubemap::Rigid3d circle_pose(double along, double outward = 0.0);

/// The project's default vocabulary (data/vocabulary), read once.
const Vocabulary& default_vocabulary();

/// The walk, keyframe by keyframe, into a map and its database.
class CircleWalk {
 public:
  /// `vocabulary` must outlive the walk (its database keeps it).
  explicit CircleWalk(const Vocabulary& vocabulary, FarSide far = FarSide::kOwn,
                      Revisit revisit = Revisit::kNewPoints);

  /// Keyframe i where the camera truly is; the revisits run 0.15 m outside the first round.
  static cubemap::Rigid3d true_pose(int i) { return circle_pose(i, i >= kAround ? 0.15 : 0.0); }
  static Eigen::Vector3d true_centre(int i) { return true_pose(i).inverse().translation; }
  /// The map's world from the true world at keyframe i: the drift accumulated by then. It
  /// builds up over the far side of the circle (keyframes 24-40) and holds before and after,
  /// so that the map near the start and near the revisits is consistent in itself, as bundle
  /// adjustment leaves a map: 4 % in scale, 1.5 deg in yaw and 0.33 m by the end.
  static cubemap::Similarity3d drift(int i) {
    const double x = std::clamp((i - (kUndrifted - 1)) / 16.0, 0.0, 1.0), f = x * x * (3 - 2 * x);
    return cubemap::Similarity3d(
        1.0 + 0.04 * f, Eigen::Quaterniond(Eigen::AngleAxisd(0.026 * f, Eigen::Vector3d::UnitY())),
        f * Eigen::Vector3d(0.25, 0.05, -0.2));
  }
  /// The first keyframe past half the circle that sees 30 points the start's keyframes (0-5)
  /// saw first: where the start's place comes into view again (-1 before).
  int first_revisit() const { return first_revisit_; }

  /// Adds the next keyframe: posed and with its points where the drifted map has them, its
  /// points those it tracked again (made up to kReuse keyframes before) or new ones. After a
  /// correction of the map (a loop closed) it is posed where it truly is and tracks the
  /// first pass's points, as tracking in the corrected map would.
  /// `connect` false leaves its covisibility to be computed (a keyframe mapping has not
  /// processed yet).
  KeyFrameId add_next(bool connect = true);
  void add_all() {
    while (next_ < kKeyframes) add_next();
  }
  const World& world() const { return world_; }

  Rig rig;
  Map map;
  KeyframeDatabase database;

 private:
  World world_;
  Revisit revisit_;
  int next_ = 0, first_revisit_ = -1;
  std::unordered_map<size_t, MapPointId> first_point_;  ///< world point -> the first pass's
  std::unordered_map<size_t, std::pair<MapPointId, int>> made_;  ///< world point -> (point, maker)
  std::unordered_map<size_t, int> first_made_;  ///< world point -> the keyframe that first saw it
};

/// RMS distance (m) of keyframes [0, last] of the walk's map from where they truly are.
double centre_rms(const Map& map, int last);
/// The same after aligning the map's keyframe centres to the true ones by a similarity (the
/// map's frame is not the true one when a loop moved the first visit's side).
double aligned_centre_rms(const Map& map, int last);

}  // namespace cubemap_slam::test
