#include "circle_walk.h"

#include <random>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/place/vocabulary_io.h"

namespace cubemap_slam::test {
namespace {

double wrapped(double angle) { return std::remainder(angle, 2 * M_PI); }

}  // namespace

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
    w.descriptors.push_back(random_descriptor(rng));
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

cubemap::Rigid3d circle_pose(double along, double outward) {
  const double theta = 2 * M_PI * along / kAround;
  const double r = kRadius + outward;
  return camera_at(Eigen::Vector3d(r * std::cos(theta), 0, r * std::sin(theta)), -theta);
}

const Vocabulary& default_vocabulary() {
  static const Vocabulary v = read_vocabulary(CUBEMAP_DEFAULT_VOCABULARY);
  return v;
}

CircleWalk::CircleWalk(const Vocabulary& vocabulary, FarSide far, Revisit revisit)
    : rig(Rig::cube(cubemap::lafida_cam0_camera(), 400, 24)),
      database(vocabulary),
      world_(walled_circle(far, 5)),
      revisit_(revisit) {}

KeyFrameId CircleWalk::add_next(bool connect) {
  const int i = next_++;
  const cubemap::Rigid3d truth = true_pose(i);
  // Once a loop corrected the map, tracking goes on in the first visit's world, on its
  // points (the loop fused the revisit's into them).
  const bool after_loop = map.corrections() > 0;
  // After a relocalization against the start, likewise (and nothing made before it is
  // tracked again).
  const bool relocalized = revisit_ == Revisit::kRelocalized && i >= kRelocalizedAt;
  const cubemap::Similarity3d d = after_loop || relocalized ? cubemap::Similarity3d() : drift(i);
  std::vector<size_t> seen;
  const auto features = observe(rig, world_, truth, &seen, kSightM);
  size_t start_points = 0;  // seen first by the start's keyframes (0-5)
  const cubemap::Rigid3d estimate = (cubemap::Similarity3d(truth) * d.inverse()).rigid_pose();
  const KeyFrameId kf =
      relocalized && i == kRelocalizedAt
          ? map.add_keyframe_with_points(i, 0.5 * i, estimate, features, {}, KeyFrameId{2})
          : map.add_keyframe(i, 0.5 * i, estimate, features);
  for (size_t k = 0; k < seen.size(); ++k) {
    const auto first = first_made_.emplace(seen[k], i).first;
    start_points += first->second <= 5 && i >= kAround / 2;
    const auto old = first_point_.find(seen[k]);
    const bool joined = revisit_ == Revisit::kJoinedByTracking && i >= kJoinedFrom &&
                        first->second <= 5 && seen[k] % 4 == 0;
    if ((after_loop || joined || relocalized) && old != first_point_.end() &&
        map.try_add_observation(old->second, kf, k)) {
      continue;
    }
    const auto made = made_.find(seen[k]);
    // (try_: a loop closing thread may have fused the point away meanwhile.)
    if (made != made_.end() && i - made->second.second <= kReuse &&
        (!relocalized || made->second.second >= kRelocalizedAt) &&
        map.try_add_observation(made->second.first, kf, k)) {
      continue;
    }
    const MapPointId p = map.add_map_point(d * world_.points[seen[k]], kf);
    if (!map.try_add_observation(p, kf, k)) {  // a loop's fusion linked the keypoint meanwhile
      map.remove_map_point(p);
      continue;
    }
    made_[seen[k]] = {p, i};
    if (i < kAround / 2) first_point_.emplace(seen[k], p);
  }
  if (first_revisit_ < 0 && start_points >= 30) first_revisit_ = i;
  if (connect) map.update_connections(kf);
  database.add_keyframe(kf, *features);
  return kf;
}

double aligned_centre_rms(const Map& map, int last) {
  std::vector<Eigen::Vector3d> estimated, truth;
  for (int i = 0; i <= last; ++i) {
    estimated.push_back(map.keyframe_pose(i)->inverse().translation);
    truth.push_back(CircleWalk::true_centre(i));
  }
  const cubemap::Similarity3d align = cubemap::umeyama_alignment(estimated, truth);
  double sum = 0.0;
  for (size_t i = 0; i < truth.size(); ++i) sum += (align * estimated[i] - truth[i]).squaredNorm();
  return std::sqrt(sum / truth.size());
}

double centre_rms(const Map& map, int last) {
  double sum = 0.0;
  for (int i = 0; i <= last; ++i)
    sum += (map.keyframe_pose(i)->inverse().translation - CircleWalk::true_centre(i)).squaredNorm();
  return std::sqrt(sum / (last + 1));
}

}  // namespace cubemap_slam::test
