#include "cubemap_slam/mapping/point_creation.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cubemap/epipolar.h"
#include "cubemap/triangulation.h"
#include "cubemap_slam/features/best_match.h"

namespace cubemap_slam {
namespace {

std::vector<size_t> free_keypoints(const KeyFrame& kf) {
  std::vector<size_t> free;
  for (size_t i = 0; i < kf.points.size(); ++i)
    if (kf.points[i] == kNoMapPoint) free.push_back(i);
  return free;
}

}  // namespace

double median_scene_depth(const Map& map, const KeyFrame& kf) {
  std::vector<double> depths;
  for (const auto& [id, position] : map.positions(linked_points(kf.points)))
    depths.push_back((kf.cam_from_world * position).norm());
  if (depths.empty()) return 0.0;
  const auto middle = depths.begin() + depths.size() / 2;
  std::nth_element(depths.begin(), middle, depths.end());
  return *middle;
}

std::vector<TwoViewMatch> match_for_triangulation(const KeyFrame& kf1, const KeyFrame& kf2,
                                                  const cubemap::EpipolarInlierMetric& metric,
                                                  const PointCreationOptions& options,
                                                  const FeatureVector* words1,
                                                  const FeatureVector* words2) {
  const FrameFeatures& f1 = *kf1.features;
  const FrameFeatures& f2 = *kf2.features;
  cubemap::EpipolarModel model;
  model.cam2_from_cam1 = kf2.cam_from_world * kf1.cam_from_world.inverse();
  model.essential = cubemap::essential_from_pose(model.cam2_from_cam1);
  std::vector<int> best_for_2(f2.size(), BestMatch::kNone);
  std::vector<long> match_of_2(f2.size(), -1);
  // Candidate pairs: the free keypoints of kf1 with those of kf2, all of them or per node.
  std::vector<std::pair<std::vector<size_t>, std::vector<size_t>>> groups;
  if (words1 && words2) {
    for_each_shared_node(*words1, *words2,
                         [&](const std::vector<uint32_t>& in1, const std::vector<uint32_t>& in2) {
                           std::pair<std::vector<size_t>, std::vector<size_t>> g;
                           for (uint32_t i : in1)
                             if (i < kf1.points.size() && kf1.points[i] == kNoMapPoint)
                               g.first.push_back(i);
                           for (uint32_t j : in2)
                             if (j < kf2.points.size() && kf2.points[j] == kNoMapPoint)
                               g.second.push_back(j);
                           if (!g.first.empty() && !g.second.empty())
                             groups.push_back(std::move(g));
                         });
  } else {
    groups.push_back({free_keypoints(kf1), free_keypoints(kf2)});
  }
  for (const auto& [ones, twos] : groups)
    for (size_t i : ones) {
      const FaceKeypoint& k1 = f1.keypoints()[i];
      const uint8_t* d1 = f1.descriptor(i);
      BestMatch m;
      for (size_t j : twos) {
        const FaceKeypoint& k2 = f2.keypoints()[j];
        if (std::abs(k1.level - k2.level) > options.max_level_difference) continue;
        const int d = hamming_distance(d1, f2.descriptor(j));
        // The epipolar test (the costly part) only for candidates that could still count.
        if (d > options.max_descriptor_distance || d >= m.second) continue;
        if (metric.is_inlier(model, {k1.measurement(), k2.measurement()})) m.offer(d, j);
      }
      if (!m.accepted(options.max_descriptor_distance, options.ratio)) continue;
      if (m.best >= best_for_2[m.index]) continue;
      best_for_2[m.index] = m.best;
      match_of_2[m.index] = static_cast<long>(i);
    }
  std::vector<TwoViewMatch> matches;
  for (size_t j = 0; j < f2.size(); ++j)
    if (match_of_2[j] >= 0) matches.push_back({static_cast<size_t>(match_of_2[j]), j});
  return matches;
}

std::vector<MapPointId> create_map_points(Map& map, const Rig& rig, KeyFrameId kf_id,
                                          const std::vector<KeyFrameId>& neighbours,
                                          const FeatureNoise& noise,
                                          const PointCreationOptions& options,
                                          const KeyframeDatabase* database) {
  std::vector<MapPointId> created;
  const auto kf_words = database ? database->words(kf_id) : nullptr;
  const auto metric =
      cubemap::make_inlier_metric(options.epipolar_metric, rig.faces(), options.epipolar);
  const double min_parallax = options.min_parallax_degrees * M_PI / 180.0;
  for (KeyFrameId other_id : neighbours) {
    // Fresh copies each time: the previous neighbour's points now occupy keypoints of kf.
    const auto kf = map.keyframe(kf_id);
    const auto other = map.keyframe(other_id);
    if (!kf || !other || !kf->features || !other->features) continue;
    const double baseline =
        (kf->cam_from_world.inverse().translation - other->cam_from_world.inverse().translation)
            .norm();
    const double depth = median_scene_depth(map, *other);
    if (depth <= 0.0 || baseline / depth < options.min_baseline_ratio) continue;
    const cubemap::Rigid3d other_from_kf = other->cam_from_world * kf->cam_from_world.inverse();
    const cubemap::Rigid3d world_from_kf = kf->cam_from_world.inverse();
    // (A partner camera's keyframe has its words there too, outside the inverted file.)
    const std::shared_ptr<const KeyframeWords> other_words =
        database ? database->words(other_id) : nullptr;
    const bool guided = kf_words && other_words;
    for (const TwoViewMatch& m : match_for_triangulation(
             *kf, *other, *metric, options, guided ? &kf_words->features : nullptr,
             guided ? &other_words->features : nullptr)) {
      const FaceKeypoint& k1 = kf->features->keypoints()[m.index1];
      const FaceKeypoint& k2 = other->features->keypoints()[m.index2];
      const cubemap::TwoViewTriangulation t = cubemap::triangulate_two_view(
          other_from_kf, {k1.measurement(), k2.measurement()}, rig.faces());
      if (!t.in_front() || t.parallax < min_parallax) continue;
      const double bound1 = std::sqrt(options.reprojection_chi2) * noise.sigma(k1.level);
      const double bound2 = std::sqrt(options.reprojection_chi2) * noise.sigma(k2.level);
      if (!(t.reprojection_error1_px <= bound1) || !(t.reprojection_error2_px <= bound2)) continue;
      const double distance_ratio = (other_from_kf * t.point).norm() / t.point.norm();
      const double level_ratio = std::pow(noise.level_scale_factor, k1.level - k2.level);
      const double tolerance = options.scale_consistency * noise.level_scale_factor;
      if (!(distance_ratio * tolerance >= level_ratio && distance_ratio <= level_ratio * tolerance))
        continue;
      const MapPointId point = map.add_map_point(world_from_kf * t.point, kf_id);
      if (!map.try_add_observation(point, kf_id, m.index1) ||
          !map.try_add_observation(point, other_id, m.index2)) {
        map.remove_map_point(point);  // a keypoint was taken meanwhile
        continue;
      }
      created.push_back(point);
    }
  }
  return created;
}

}  // namespace cubemap_slam
