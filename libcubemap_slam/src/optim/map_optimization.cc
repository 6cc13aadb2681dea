#include "cubemap_slam/optim/map_optimization.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

namespace cubemap_slam {

double FeatureNoise::sigma(int level) const {
  return sigma_px * std::pow(level_scale_factor, level);
}

FaceObservation face_observation(const Rig& rig, const FrameFeatures& features, size_t keypoint,
                                 const FeatureNoise& noise) {
  const FaceKeypoint& k = features.keypoints().at(keypoint);
  FaceObservation o;
  o.face = rig.faces().at(k.face);
  o.pixel = k.pixel;
  o.bearing = k.bearing;
  o.sigma_px = noise.sigma(k.level);
  return o;
}

PoseOptimizationResult optimize_frame_pose(Frame& frame, const Map& map, const Rig& rig,
                                           const FeatureNoise& noise,
                                           const PoseOptimizationOptions& options,
                                           const std::vector<cubemap::Rigid3d>& partner_from_cam) {
  if (!frame.cam_from_world || !frame.features) {
    throw std::invalid_argument(
        "optimize_frame_pose: the frame needs features and an initial pose");
  }
  // The cameras searched: the frame's own (0) and its partners' with matches.
  struct Camera {
    std::vector<MapPointId>* points;
    const FrameFeatures* features;
    std::optional<cubemap::Rigid3d> from_cam;
  };
  std::vector<Camera> cameras{{&frame.points, frame.features.get(), std::nullopt}};
  const size_t partners = std::min(
      {frame.partner_points.size(), frame.partner_features.size(), partner_from_cam.size()});
  for (size_t k = 0; k < partners; ++k)
    if (!frame.partner_points[k].empty() && frame.partner_features[k])
      cameras.push_back(
          {&frame.partner_points[k], frame.partner_features[k]->get().get(), partner_from_cam[k]});
  const auto positions = map.positions(frame.matched_points());
  std::vector<PointObservation> observations;
  std::vector<std::pair<size_t, size_t>> keypoints;  // (camera, keypoint)
  for (size_t c = 0; c < cameras.size(); ++c) {
    std::vector<MapPointId>& points = *cameras[c].points;
    for (size_t i = 0; i < points.size(); ++i) {
      if (points[i] == kNoMapPoint) continue;
      const auto it = positions.find(points[i]);
      if (it == positions.end()) {
        points[i] = kNoMapPoint;  // removed by mapping meanwhile
        continue;
      }
      observations.push_back(
          {it->second, face_observation(rig, *cameras[c].features, i, noise), cameras[c].from_cam});
      keypoints.emplace_back(c, i);
    }
  }
  PoseOptimizationResult result = optimize_pose(*frame.cam_from_world, observations, options);
  if (!result.success) return result;
  frame.cam_from_world = result.cam_from_world;
  for (size_t n = 0; n < keypoints.size(); ++n) {
    if (!result.inliers[n])
      (*cameras[keypoints[n].first].points)[keypoints[n].second] = kNoMapPoint;
  }
  return result;
}

MapBundle read_map_bundle(const Map& map, const Rig& rig, const std::vector<KeyFrameId>& free,
                          const std::vector<KeyFrameId>& fixed, const FeatureNoise& noise) {
  MapBundle bundle;
  BundleProblem& problem = bundle.problem;
  std::unordered_map<KeyFrameId, int> pose_index;
  std::vector<KeyFrame> frames;  // per pose
  // A stereo partner's measurements go on its base's pose (AttachedCameraCost) when the base
  // is in the problem; a partner without its base holds.
  std::vector<KeyFrame> partners;                         // read, then attached or added
  std::vector<KeyFrame> attached;                         // per bundle.partners
  std::unordered_map<KeyFrameId, size_t> attached_index;  // into attached
  auto add_pose = [&](KeyFrame kf, bool is_fixed) {
    if (pose_index.count(kf.id)) return;
    pose_index[kf.id] = static_cast<int>(problem.poses.size());
    problem.poses.push_back(kf.cam_from_world);
    problem.pose_fixed.push_back(is_fixed);
    bundle.keyframes.push_back(kf.id);
    frames.push_back(std::move(kf));
  };
  for (const auto& [ids, is_fixed] : {std::pair{&fixed, true}, std::pair{&free, false}}) {
    for (KeyFrameId id : *ids) {
      auto kf = map.keyframe(id);
      if (!kf) continue;
      if (kf->rig_base)
        partners.push_back(std::move(*kf));
      else
        add_pose(std::move(*kf), is_fixed);
    }
  }
  for (KeyFrame& partner : partners) {
    const auto base = pose_index.find(*partner.rig_base);
    if (base != pose_index.end()) {
      attached_index[partner.id] = attached.size();
      bundle.partners.push_back({partner.id, base->second, partner.cam_from_base});
      attached.push_back(std::move(partner));
    } else {
      add_pose(std::move(partner), true);
    }
  }
  // Points seen by a free keyframe (or a partner attached to one), with their observations in
  // any keyframe of the problem.
  std::vector<MapPointId> seen_by_free;  // in the order the free keyframes list them
  std::unordered_set<MapPointId> listed;
  const auto list_points = [&](const KeyFrame& kf) {
    for (MapPointId p : kf.points)
      if (p != kNoMapPoint && listed.insert(p).second) seen_by_free.push_back(p);
  };
  for (const KeyFrame& kf : frames)
    if (!problem.pose_fixed[pose_index[kf.id]]) list_points(kf);
  for (size_t i = 0; i < attached.size(); ++i)
    if (!problem.pose_fixed[bundle.partners[i].pose]) list_points(attached[i]);
  for (const PointTrack& track : map.point_tracks(seen_by_free)) {
    const int index = static_cast<int>(problem.points.size());
    problem.points.push_back(track.position);
    bundle.points.push_back(track.id);
    for (const auto& [kf_id, keypoint] : track.observations) {
      if (const auto it = pose_index.find(kf_id); it != pose_index.end()) {
        const KeyFrame& observer = frames[it->second];
        problem.observations.push_back({it->second, index,
                                        face_observation(rig, *observer.features, keypoint, noise),
                                        std::nullopt});
      } else if (const auto a = attached_index.find(kf_id); a != attached_index.end()) {
        const MapBundle::AttachedPartner& link = bundle.partners[a->second];
        problem.observations.push_back(
            {link.pose, index,
             face_observation(rig, *attached[a->second].features, keypoint, noise),
             link.cam_from_base});
      }
    }
  }
  return bundle;
}

BundleResult bundle_adjust_map(Map& map, const Rig& rig, const std::vector<KeyFrameId>& free,
                               const std::vector<KeyFrameId>& fixed, const FeatureNoise& noise,
                               const BundleOptions& options) {
  MapBundle bundle = read_map_bundle(map, rig, free, fixed, noise);
  const BundleResult result = bundle_adjust(bundle.problem, options);
  if (!result.success) return result;
  const BundleProblem& problem = bundle.problem;
  const auto update = map.hold_for_update();  // written back between two tracked frames
  for (size_t i = 0; i < bundle.keyframes.size(); ++i) {
    if (!problem.pose_fixed[i]) map.set_keyframe_pose(bundle.keyframes[i], problem.poses[i]);
  }
  for (size_t j = 0; j < bundle.points.size(); ++j) {
    if (map.map_point(bundle.points[j]))
      map.set_map_point_position(bundle.points[j], problem.points[j]);
  }
  return result;
}

}  // namespace cubemap_slam
