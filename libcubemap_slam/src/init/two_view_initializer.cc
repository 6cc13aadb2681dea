#include "cubemap_slam/init/two_view_initializer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cubemap_slam/features/best_match.h"
#include "cubemap_slam/optim/map_optimization.h"

namespace cubemap_slam {
void InitializerOptions::validate() const {
  if (!(search_radius_fraction > 0.0) || max_descriptor_distance < 0 ||
      !(ratio > 0.0 && ratio <= 1.0) || min_matches < 8 || min_points < 5 || !(sigma_px > 0.0) ||
      level_scale_factor < 1.0) {
    throw std::invalid_argument("InitializerOptions: a value is out of range");
  }
  ransac.validate();
  recovery.validate();
  bundle.validate();
}

std::vector<TwoViewMatch> match_for_initialization(const Rig& rig, const FrameFeatures& frame1,
                                                   const FrameFeatures& frame2,
                                                   const InitializerOptions& options) {
  const double radius = options.search_radius_fraction * rig.faces().front().width;
  constexpr int kUnmatched = std::numeric_limits<int>::max();
  std::vector<int> best_for_2(frame2.size(), kUnmatched);
  std::vector<long> match_of_2(frame2.size(), -1);
  for (size_t i = 0; i < frame1.size(); ++i) {
    const FaceKeypoint& k = frame1.keypoints()[i];
    BestMatch m;
    for (size_t j : search_by_bearing(rig, frame2, k.bearing, radius, k.level, k.level))
      m.offer(hamming_distance(frame1.descriptor(i), frame2.descriptor(j)), j);
    if (!m.accepted(options.max_descriptor_distance, options.ratio, /*strict=*/true)) continue;
    if (m.best >= best_for_2[m.index]) continue;  // frame 2's keypoint has a better partner
    best_for_2[m.index] = m.best;
    match_of_2[m.index] = static_cast<long>(i);
  }
  std::vector<TwoViewMatch> matches;
  for (size_t j = 0; j < frame2.size(); ++j) {
    if (match_of_2[j] >= 0) matches.push_back({static_cast<size_t>(match_of_2[j]), j});
  }
  // Rotation consistency among matches that stay on one face (angles are per face image).
  std::vector<float> changes;
  std::vector<size_t> same_face;
  for (size_t m = 0; m < matches.size(); ++m) {
    const FaceKeypoint& a = frame1.keypoints()[matches[m].index1];
    const FaceKeypoint& b = frame2.keypoints()[matches[m].index2];
    if (a.face != b.face) continue;
    changes.push_back(b.angle - a.angle);
    same_face.push_back(m);
  }
  const std::vector<char> keep = rotation_consistent(changes);
  std::vector<char> drop(matches.size(), 0);
  for (size_t n = 0; n < same_face.size(); ++n) drop[same_face[n]] = !keep[n];
  std::vector<TwoViewMatch> kept;
  for (size_t m = 0; m < matches.size(); ++m) {
    if (!drop[m]) kept.push_back(matches[m]);
  }
  return kept;
}

TwoViewInitialization initialize_two_view(const Rig& rig, const FrameFeatures& frame1,
                                          const FrameFeatures& frame2,
                                          const InitializerOptions& options) {
  options.validate();
  TwoViewInitialization result;
  const std::vector<TwoViewMatch> matches = match_for_initialization(rig, frame1, frame2, options);
  result.candidate_matches = matches.size();
  if (matches.size() < options.min_matches) {
    result.reason = "only " + std::to_string(matches.size()) + " matches (need " +
                    std::to_string(options.min_matches) + ")";
    return result;
  }
  std::vector<cubemap::BearingCorrespondence> correspondences;
  for (const TwoViewMatch& m : matches) {
    correspondences.push_back(
        {frame1.keypoints()[m.index1].measurement(), frame2.keypoints()[m.index2].measurement()});
  }
  cubemap::InlierThreshold threshold;
  threshold.sigma_px = options.sigma_px;
  threshold.level_scale_factor = options.level_scale_factor;
  const auto metric = cubemap::make_inlier_metric(options.metric, rig.faces(), threshold);
  const cubemap::EssentialResult essential =
      cubemap::estimate_essential(correspondences, *metric, options.ransac);
  result.ransac = essential.stats;
  if (!essential.success) {
    result.reason = "no essential matrix fits the matches";
    return result;
  }
  const cubemap::PoseRecoveryResult pose = cubemap::recover_pose(
      essential.model.essential, correspondences, essential.inliers, rig.faces(), options.recovery);
  if (!pose.success()) {
    result.reason = pose.reason;
    return result;
  }
  // Global BA of the two views and their points (the first view fixed), r_u per face.
  const FeatureNoise noise{options.sigma_px, options.level_scale_factor};
  BundleProblem problem;
  problem.poses = {cubemap::Rigid3d(), pose.cam2_from_cam1};
  problem.pose_fixed = {1, 0};
  std::vector<size_t> used;
  for (size_t m = 0; m < matches.size(); ++m) {
    if (!pose.good[m]) continue;
    const int point = static_cast<int>(problem.points.size());
    problem.points.push_back(pose.points[m]);
    problem.observations.push_back(
        {0, point, face_observation(rig, frame1, matches[m].index1, noise), std::nullopt});
    problem.observations.push_back(
        {1, point, face_observation(rig, frame2, matches[m].index2, noise), std::nullopt});
    used.push_back(m);
  }
  if (!bundle_adjust(problem, options.bundle).success) {
    result.reason = "bundle adjustment failed";
    return result;
  }
  // Keep the points that reproject within chi2 in both views and lie in front of both.
  std::vector<double> depths;
  for (size_t p = 0; p < used.size(); ++p) {
    bool good = true;
    for (int view = 0; view < 2; ++view) {
      const BundleObservation& o = problem.observations[2 * p + view];
      const PointObservation po{problem.points[p], o.observation, std::nullopt};
      good = good && whitened_squared_error(ResidualMetric::kReprojection, problem.poses[view],
                                            po) <= options.bundle.huber_chi2;
      good = good && (problem.poses[view] * problem.points[p]).dot(o.observation.bearing) > 0.0;
    }
    if (!good) continue;
    result.matches.push_back(matches[used[p]]);
    result.points.push_back(problem.points[p]);
    depths.push_back(problem.points[p].norm());
  }
  if (result.points.size() < options.min_points) {
    result.reason = "only " + std::to_string(result.points.size()) +
                    " points after bundle adjustment (need " + std::to_string(options.min_points) +
                    ")";
    result.points.clear();
    result.matches.clear();
    return result;
  }
  // Scale: median depth (distance along the bearings) in frame 1 becomes 1.
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  const double scale = 1.0 / depths[depths.size() / 2];
  for (Eigen::Vector3d& p : result.points) p *= scale;
  result.cam2_from_world = problem.poses[1];
  result.cam2_from_world.translation *= scale;
  result.success = true;
  return result;
}

}  // namespace cubemap_slam
