#include "cubemap_slam/tracking/relocalization.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

namespace cubemap_slam {
namespace {

void clear_matches_and_pose(Frame& frame) {
  frame.points.assign(frame.points.size(), kNoMapPoint);
  frame.partner_points.clear();
  frame.cam_from_world.reset();
}

// Every camera's pose of a rig: camera 0 at the body's origin, partner k at partners[k - 1].
std::vector<cubemap::Rigid3d> rig_cameras(const std::vector<cubemap::Rigid3d>& partners) {
  std::vector<cubemap::Rigid3d> cameras{cubemap::Rigid3d()};
  cameras.insert(cameras.end(), partners.begin(), partners.end());
  return cameras;
}

}  // namespace

double centre_uncertainty_ratio(const Frame& frame, const Map& map, const Rig& rig,
                                const FeatureNoise& noise,
                                const std::vector<cubemap::Rigid3d>& partner_from_cam) {
  if (!frame.cam_from_world || !frame.features) return std::numeric_limits<double>::infinity();
  const cubemap::RigFaceViews faces =
      cubemap::RigFaceViews::repeated(rig.faces(), rig_cameras(partner_from_cam));
  // Camera 0's matches, then each searched partner's, on that camera's faces.
  std::vector<std::pair<const std::vector<MapPointId>*, const FrameFeatures*>> cameras{
      {&frame.points, frame.features.get()}};
  const size_t partners = std::min(
      {frame.partner_points.size(), frame.partner_features.size(), partner_from_cam.size()});
  for (size_t k = 0; k < partners; ++k)
    cameras.emplace_back(&frame.partner_points[k], frame.partner_features[k]
                                                       ? frame.partner_features[k]->get().get()
                                                       : nullptr);
  const auto positions = map.positions(frame.matched_points());
  std::vector<cubemap::PointBearing> data;
  std::vector<double> distances;
  for (size_t c = 0; c < cameras.size(); ++c) {
    const auto& [points, features] = cameras[c];
    if (!features) continue;
    for (size_t i = 0; i < points->size() && i < features->size(); ++i) {
      const auto p = positions.find((*points)[i]);
      if ((*points)[i] == kNoMapPoint || p == positions.end()) continue;
      cubemap::BearingMeasurement m = features->keypoints()[i].measurement();
      m.face += static_cast<int>(c * rig.faces().size());
      data.push_back(cubemap::PointBearing{p->second, m});
      distances.push_back((faces.cam_from_body[c] * (*frame.cam_from_world * p->second)).norm());
    }
  }
  if (data.size() < 3) return std::numeric_limits<double>::infinity();
  Eigen::Matrix3d covariance;
  if (!cubemap::rig_centre_covariance(*frame.cam_from_world, data, faces, noise.sigma_px,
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
    : map_(map),
      database_(database),
      rig_(rig),
      noise_(noise),
      pose_(pose),
      options_(options),
      rig_faces_(cubemap::RigFaceViews::repeated(rig.faces(), rig_cameras(options.partners))) {
  options_.ransac.level_scale_factor = noise.level_scale_factor;
  options_.ransac.sigma_px = noise.sigma_px;
  options_.ransac.validate();
  options_.rig_ransac.level_scale_factor = noise.level_scale_factor;
  options_.rig_ransac.sigma_px = noise.sigma_px;
  options_.rig_ransac.validate();
}

std::optional<KeyFrame> Relocalizer::camera_keyframe(const KeyFrame& candidate,
                                                     uint32_t camera) const {
  if (camera == 0) return candidate;
  const auto partner_of = [&](const KeyFrame& base) -> std::optional<KeyFrame> {
    for (KeyFrameId id : base.rig_partners)
      if (auto partner = map_.keyframe(id); partner && partner->camera == camera) return partner;
    return std::nullopt;
  };
  if (auto partner = partner_of(candidate)) return partner;
  // Not every keyframe has every partner's (a partner needs matches of the local map): the
  // partner of the candidate's best covisible keyframe that has one sees the same place.
  for (KeyFrameId id : map_.best_covisible(candidate.id, options_.partner_neighbours)) {
    const auto neighbour = map_.keyframe(id);
    if (!neighbour || neighbour->camera != 0) continue;
    if (auto partner = partner_of(*neighbour)) return partner;
  }
  return std::nullopt;
}

bool Relocalizer::try_candidate(Frame& frame, const CameraWords& words, KeyFrameId candidate,
                                uint64_t seed, size_t* inliers, size_t* partner_inliers,
                                double* centre_ratio) const {
  *inliers = 0;
  *partner_inliers = 0;
  *centre_ratio = std::numeric_limits<double>::infinity();
  clear_matches_and_pose(frame);
  const auto kf = map_.keyframe(candidate);
  if (!kf || !kf->features) return false;

  // 2D-3D correspondences on bearings, each camera's keypoints matched to the candidate's
  // keyframe of the same camera; a partner's measurements on its faces of rig_faces_.
  struct Correspondence {
    size_t camera, keypoint;
    MapPointId point;
  };
  const size_t faces_per_camera = rig_.faces().size();
  std::vector<cubemap::PointBearing> data;
  std::vector<Correspondence> used;
  std::vector<std::vector<MapPointId>> candidate_points(words.size());
  std::vector<std::shared_ptr<const FrameFeatures>> features(words.size());
  for (size_t c = 0; c < words.size(); ++c) {
    if (!words[c]) continue;
    features[c] = c == 0 ? frame.features : frame.partner_features[c - 1]->get();
    const std::optional<KeyFrame> seen = camera_keyframe(*kf, static_cast<uint32_t>(c));
    const auto seen_words = seen ? database_.words(seen->id) : nullptr;
    if (!seen || !seen->features || !seen_words) continue;
    const auto matches =
        match_by_words(*seen->features, seen_words->features, linked_mask(seen->points),
                       *features[c], *words[c], {}, options_.bow_match);
    std::vector<MapPointId> ids;
    for (const auto& [i, j] : matches) ids.push_back(seen->points[i]);
    const auto positions = map_.positions(ids);
    for (const auto& [i, j] : matches) {
      const auto p = positions.find(seen->points[i]);
      if (p == positions.end()) continue;
      cubemap::BearingMeasurement m = features[c]->keypoints()[j].measurement();
      m.face += static_cast<int>(c * faces_per_camera);
      data.push_back(cubemap::PointBearing{p->second, m});
      used.push_back(Correspondence{c, j, seen->points[i]});
    }
    candidate_points[c] = linked_points(seen->points);
  }
  if (data.size() < options_.min_bow_matches) return false;

  const uint64_t candidate_seed = seed ^ (candidate * 0x9e3779b97f4a7c15ull);
  const bool non_central =
      std::any_of(used.begin(), used.end(), [](const Correspondence& u) { return u.camera != 0; });
  std::vector<char> ransac_inliers;
  if (non_central) {
    cubemap::GeneralizedAbsolutePoseOptions ransac = options_.rig_ransac;
    ransac.ransac.seed = candidate_seed;
    const cubemap::GeneralizedAbsolutePoseResult pose = cubemap::estimate_generalized_absolute_pose(
        data, rig_faces_, ransac, options_.min_ransac_inliers);
    if (!pose.success) return false;
    frame.cam_from_world = pose.body_from_world;
    ransac_inliers = pose.inliers;
  } else {
    cubemap::AbsolutePoseOptions ransac = options_.ransac;
    ransac.ransac.seed = candidate_seed;
    const cubemap::AbsolutePoseResult pose =
        cubemap::estimate_absolute_pose(data, rig_.faces(), ransac, options_.min_ransac_inliers);
    if (!pose.success) return false;
    frame.cam_from_world = pose.cam_from_world;
    ransac_inliers = pose.inliers;
  }
  // The partners' matches (partner k at k - 1), empty where a partner is not searched.
  frame.partner_points.assign(words.size() - 1, {});
  for (size_t c = 1; c < words.size(); ++c)
    if (features[c]) frame.partner_points[c - 1].assign(features[c]->size(), kNoMapPoint);
  for (size_t n = 0; n < used.size(); ++n) {
    if (!ransac_inliers[n]) continue;
    const Correspondence& u = used[n];
    (u.camera == 0 ? frame.points : frame.partner_points[u.camera - 1])[u.keypoint] = u.point;
  }
  const auto optimise = [&]() {
    return optimize_frame_pose(frame, map_, rig_, noise_, pose_, options_.partners);
  };
  PoseOptimizationResult r = optimise();
  if (!r.success || r.num_inliers < options_.min_ransac_inliers) return false;

  // More of the candidate's points by projection in every camera, then optimise again
  // (ORB-SLAM's two passes).
  const auto search = [&](const ProjectionSearchOptions& search_options) {
    search_by_projection(frame, *frame.cam_from_world, map_, candidate_points[0], rig_,
                         search_options);
    for (size_t c = 1; c < words.size(); ++c) {
      if (!features[c] || candidate_points[c].empty()) continue;
      Frame seen(frame.index, frame.timestamp, features[c]);
      seen.points = std::move(frame.partner_points[c - 1]);
      search_by_projection(seen, options_.partners[c - 1] * *frame.cam_from_world, map_,
                           candidate_points[c], rig_, search_options);
      frame.partner_points[c - 1] = std::move(seen.points);
    }
  };
  if (r.num_inliers < options_.min_inliers) {
    search(options_.wide_search);
    r = optimise();
    if (!r.success) return false;
    if (r.num_inliers < options_.min_inliers && r.num_inliers > options_.min_inliers * 3 / 5) {
      search(options_.narrow_search);
      r = optimise();
      if (!r.success) return false;
    }
  }
  *inliers = r.num_inliers;
  *partner_inliers = frame.matched_points().size() - frame.num_matched();
  if (r.num_inliers < options_.min_inliers) return false;
  *centre_ratio = centre_uncertainty_ratio(frame, map_, rig_, noise_, options_.partners);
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
  CameraWords camera_words{words.features};
  const size_t partners = std::min(options_.partners.size(), frame.partner_features.size());
  for (size_t k = 0; k < partners; ++k) {
    camera_words.emplace_back();
    if (frame.partner_features[k])
      camera_words.back() =
          words_of(database_.vocabulary(), *frame.partner_features[k]->get()).features;
  }
  size_t best_inliers = 0, ill_determined = 0;
  std::optional<Frame> best;
  for (const PlaceCandidate& c : candidates) {
    if (result.tried >= options_.max_candidates) break;
    ++result.tried;
    size_t inliers = 0, partner_inliers = 0;
    double ratio = 0.0;
    const bool verified =
        try_candidate(frame, camera_words, c.keyframe, seed, &inliers, &partner_inliers, &ratio);
    if (!verified && inliers >= options_.min_inliers) ++ill_determined;
    if (verified && inliers > result.inliers) {
      result.success = true;
      result.keyframe = c.keyframe;
      result.inliers = inliers;
      result.partner_inliers = partner_inliers;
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
