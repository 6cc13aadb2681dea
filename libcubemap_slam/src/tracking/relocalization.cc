#include "cubemap_slam/tracking/relocalization.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace cubemap_slam {
namespace {

void clear_matches_and_pose(Frame& frame) {
  frame.points.assign(frame.points.size(), kNoMapPoint);
  frame.cam_from_world.reset();
}

}  // namespace

double centre_uncertainty_ratio(const Frame& frame, const Map& map, const Rig& rig,
                                const FeatureNoise& noise) {
  if (!frame.cam_from_world || !frame.features) return std::numeric_limits<double>::infinity();
  const auto positions = map.positions(linked_points(frame.points));
  std::vector<cubemap::PointBearing> data;
  std::vector<double> distances;
  for (size_t i = 0; i < frame.points.size(); ++i) {
    const auto p = positions.find(frame.points[i]);
    if (frame.points[i] == kNoMapPoint || p == positions.end()) continue;
    data.push_back({p->second, frame.features->keypoints()[i].measurement()});
    distances.push_back((*frame.cam_from_world * p->second).norm());
  }
  if (data.size() < 3) return std::numeric_limits<double>::infinity();
  Eigen::Matrix3d covariance;
  if (!cubemap::camera_centre_covariance(*frame.cam_from_world, data, rig.faces(), noise.sigma_px,
                                         noise.level_scale_factor, &covariance))
    return std::numeric_limits<double>::infinity();
  std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
  const double median = distances[distances.size() / 2];
  const double worst =
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(covariance).eigenvalues().maxCoeff();
  return median > 0 ? std::sqrt(std::max(worst, 0.0)) / median
                    : std::numeric_limits<double>::infinity();
}

Relocalizer::Relocalizer(const Map& map, const KeyframeDatabase& database, const Rig& rig,
                         const FeatureNoise& noise, const PoseOptimizationOptions& pose,
                         const RelocalizationOptions& options)
    : map_(map), database_(database), rig_(rig), noise_(noise), pose_(pose), options_(options) {
  options_.ransac.level_scale_factor = noise.level_scale_factor;
  options_.ransac.sigma_px = noise.sigma_px;
  options_.ransac.validate();
}

bool Relocalizer::try_candidate(Frame& frame, const FeatureVector& frame_words,
                                KeyFrameId candidate, uint64_t seed, size_t* inliers,
                                double* centre_ratio) const {
  *inliers = 0;
  *centre_ratio = std::numeric_limits<double>::infinity();
  clear_matches_and_pose(frame);
  const auto kf = map_.keyframe(candidate);
  const auto kf_words = database_.words(candidate);
  if (!kf || !kf_words || !kf->features) return false;
  const auto matches = match_by_words(*kf->features, kf_words->features, linked_mask(kf->points),
                                      *frame.features, frame_words, {}, options_.bow_match);
  if (matches.size() < options_.min_bow_matches) return false;

  // 2D-3D correspondences on bearings.
  std::vector<MapPointId> ids;
  for (const auto& [i, j] : matches) ids.push_back(kf->points[i]);
  const auto positions = map_.positions(ids);
  std::vector<cubemap::PointBearing> data;
  std::vector<std::pair<size_t, MapPointId>> used;  // frame keypoint, point
  for (const auto& [i, j] : matches) {
    const auto p = positions.find(kf->points[i]);
    if (p == positions.end()) continue;
    data.push_back({p->second, frame.features->keypoints()[j].measurement()});
    used.emplace_back(j, kf->points[i]);
  }
  cubemap::AbsolutePoseOptions ransac = options_.ransac;
  ransac.ransac.seed = seed ^ (candidate * 0x9e3779b97f4a7c15ull);
  const cubemap::AbsolutePoseResult pose =
      cubemap::estimate_absolute_pose(data, rig_.faces(), ransac, options_.min_ransac_inliers);
  if (!pose.success) return false;

  for (size_t n = 0; n < used.size(); ++n)
    if (pose.inliers[n]) frame.points[used[n].first] = used[n].second;
  frame.cam_from_world = pose.cam_from_world;
  PoseOptimizationResult r = optimize_frame_pose(frame, map_, rig_, noise_, pose_);
  if (!r.success || r.num_inliers < options_.min_ransac_inliers) return false;

  // More of the candidate's points by projection, then optimise again (ORB-SLAM's two passes).
  const std::vector<MapPointId> candidate_points = linked_points(kf->points);
  if (r.num_inliers < options_.min_inliers) {
    search_by_projection(frame, *frame.cam_from_world, map_, candidate_points, rig_,
                         options_.wide_search);
    r = optimize_frame_pose(frame, map_, rig_, noise_, pose_);
    if (!r.success) return false;
    if (r.num_inliers < options_.min_inliers && r.num_inliers > options_.min_inliers * 3 / 5) {
      search_by_projection(frame, *frame.cam_from_world, map_, candidate_points, rig_,
                           options_.narrow_search);
      r = optimize_frame_pose(frame, map_, rig_, noise_, pose_);
      if (!r.success) return false;
    }
  }
  *inliers = r.num_inliers;
  if (r.num_inliers < options_.min_inliers) return false;
  *centre_ratio = centre_uncertainty_ratio(frame, map_, rig_, noise_);
  return *centre_ratio <= options_.max_centre_std_ratio;
}

RelocalizationResult Relocalizer::relocalize(Frame& frame, uint64_t seed) const {
  RelocalizationResult result;
  clear_matches_and_pose(frame);
  if (!frame.features || frame.features->size() == 0) {
    result.reason = "no features";
    return result;
  }
  const KeyframeWords words = words_of(database_.vocabulary(), *frame.features);
  const std::vector<PlaceCandidate> candidates =
      database_.relocalization_candidates(words.bow, map_, options_.query);
  result.candidates = candidates.size();
  if (candidates.empty()) {
    result.reason = "no candidate keyframe";
    return result;
  }
  size_t best_inliers = 0, ill_determined = 0;
  std::optional<Frame> best;
  for (const PlaceCandidate& c : candidates) {
    if (result.tried >= options_.max_candidates) break;
    ++result.tried;
    size_t inliers = 0;
    double ratio = 0.0;
    const bool verified = try_candidate(frame, words.features, c.keyframe, seed, &inliers, &ratio);
    if (!verified && inliers >= options_.min_inliers) ++ill_determined;
    if (verified && inliers > result.inliers) {
      result.success = true;
      result.keyframe = c.keyframe;
      result.inliers = inliers;
      result.centre_std_ratio = ratio;
      best = frame;
      if (inliers >= options_.decisive_inliers) break;
    }
    best_inliers = std::max(best_inliers, inliers);
  }
  if (best) {
    frame = std::move(*best);
    return result;
  }
  clear_matches_and_pose(frame);
  result.reason =
      "no candidate verified (" + std::to_string(result.tried) + " tried, best " +
      std::to_string(best_inliers) + " inliers" +
      (ill_determined ? ", " + std::to_string(ill_determined) + " with an ill-determined pose"
                      : std::string()) +
      ")";
  return result;
}

}  // namespace cubemap_slam
