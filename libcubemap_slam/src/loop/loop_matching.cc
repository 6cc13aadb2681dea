#include "cubemap_slam/loop/loop_matching.h"

#include <algorithm>
#include <limits>
#include <unordered_map>

#include "cubemap_slam/loop/way_from.h"
#include "cubemap_slam/map/frame.h"

namespace cubemap_slam {
namespace {

// Tries one candidate; returns the rejection reason, or empty with `match` filled.
std::string try_candidate(const Map& map, const KeyframeDatabase& database, const Rig& rig,
                          const KeyFrame& kf, const KeyframeWords& kf_words, KeyFrameId candidate,
                          const FeatureNoise& noise, const LoopMatchOptions& options, uint64_t seed,
                          LoopMatch* match) {
  const auto loop_kf = map.keyframe(candidate);
  const auto loop_words = database.words(candidate);
  if (!loop_kf || !loop_kf->features || !loop_words) return "gone";
  const auto pairs =
      match_by_words(*kf.features, kf_words.features, linked_mask(kf.points), *loop_kf->features,
                     loop_words->features, linked_mask(loop_kf->points), options.bow_match);
  std::vector<MapPointId> ids;
  for (const auto& [i, j] : pairs) ids.push_back(kf.points[i]), ids.push_back(loop_kf->points[j]);
  const auto positions = map.positions(ids);
  // Camera 1: the loop keyframe; camera 2: the keyframe.
  std::vector<cubemap::PointPair> data;
  std::vector<SimilarityMatch> refine_data;
  std::vector<std::pair<size_t, size_t>> kept;
  for (const auto& [i, j] : pairs) {
    const auto p2 = positions.find(kf.points[i]);
    const auto p1 = positions.find(loop_kf->points[j]);
    if (p1 == positions.end() || p2 == positions.end() || kf.points[i] == loop_kf->points[j])
      continue;
    cubemap::PointPair d;
    d.point1 = loop_kf->cam_from_world * p1->second;
    d.point2 = kf.cam_from_world * p2->second;
    d.measurement1 = loop_kf->features->keypoints()[j].measurement();
    d.measurement2 = kf.features->keypoints()[i].measurement();
    data.push_back(d);
    refine_data.push_back({d.point1, d.point2, face_observation(rig, *loop_kf->features, j, noise),
                           face_observation(rig, *kf.features, i, noise)});
    kept.emplace_back(i, j);
  }
  match->bow_matches = data.size();
  if (data.size() < options.min_bow_matches) return "few word matches";
  match->rigid = options.rigid_when_metric && map.is_metric(kf.map) &&
                 (loop_kf->map == kf.map || map.is_metric(loop_kf->map));
  cubemap::SimilarityOptions ransac = options.ransac;
  ransac.fix_scale = match->rigid;
  ransac.ransac.seed = seed ^ (candidate * 0x9E3779B97F4A7C15ull);
  ransac.sigma_px = noise.sigma_px;
  ransac.level_scale_factor = noise.level_scale_factor;
  const cubemap::SimilarityResult sim = cubemap::estimate_similarity(
      data, rig.faces(), rig.faces(), ransac, options.min_ransac_inliers);
  match->ransac_inliers = sim.num_inliers;
  if (!sim.success) return "no Sim(3)";
  std::vector<SimilarityMatch> inlier_data;
  std::vector<std::pair<size_t, size_t>> inlier_pairs;
  for (size_t n = 0; n < data.size(); ++n) {
    if (!sim.inliers[n]) continue;
    inlier_data.push_back(refine_data[n]);
    inlier_pairs.push_back(kept[n]);
  }
  SimilarityRefinementOptions refinement = options.refinement;
  refinement.fix_scale = match->rigid;
  const SimilarityRefinementResult refined =
      refine_similarity(sim.cam2_from_cam1, inlier_data, refinement);
  match->refined_inliers = refined.num_inliers;
  if (!refined.success || refined.num_inliers < options.min_refined_inliers)
    return "Sim(3) refinement";

  // The loop side's points, searched in the keyframe from the corrected pose.
  match->keyframe_from_loop_keyframe = refined.cam2_from_cam1;
  match->corrected_cam_from_world =
      match->keyframe_from_loop_keyframe * cubemap::Similarity3d(loop_kf->cam_from_world);
  const Eigen::Vector3d centre = kf.cam_from_world.inverse().translation;
  const Eigen::Vector3d corrected_centre = match->corrected_cam_from_world.inverse().translation;
  const std::vector<KeyframeNode> graph = map.pose_graph(kf.map);
  const WayFrom from_loop(graph, candidate);
  // Across maps of the atlas (a merge) no way joins the two: no drift bound, and every
  // neighbour tried is on the keyframe's side.
  const bool across_maps = loop_kf->map != kf.map;
  if (across_maps) {
    match->correction_ratio = std::numeric_limits<double>::quiet_NaN();
  } else {
    const double way = from_loop.to(kf.id);
    match->correction_ratio = way > 0 ? (corrected_centre - centre).norm() / way
                                      : std::numeric_limits<double>::infinity();
    if (match->correction_ratio > options.max_correction_ratio) return "beyond drift";
  }
  std::vector<KeyFrameId> loop_side = map.best_covisible(candidate, 1000);
  loop_side.push_back(candidate);
  match->loop_side_points = map.points_of(loop_side);
  Frame frame(kf.frame_index, kf.timestamp, kf.features);
  for (size_t n = 0; n < inlier_pairs.size(); ++n)
    if (refined.inliers[n])
      frame.points[inlier_pairs[n].first] = loop_kf->points[inlier_pairs[n].second];
  const cubemap::Rigid3d pose = match->corrected_cam_from_world.rigid_pose();
  search_by_projection(frame, pose, map, match->loop_side_points, rig, options.search);
  match->inliers = frame.num_matched();
  const size_t own = linked_points(kf.points).size();
  if (match->inliers < options.min_inliers ||
      static_cast<double>(match->inliers) < options.min_inlier_share * static_cast<double>(own))
    return "few loop points";
  if (options.verify_keyframes > 0) {
    // Where the keyframe's neighbours are, the loop must hold too. Those on its side of the
    // loop (nearer it along the way than the loop keyframe; a revisit tracking joined has
    // neighbours on the loop's side, which the correction does not move) are placed where the
    // loop puts the keyframe, and search the loop side's points from there.
    const WayFrom from_keyframe(graph, kf.id);
    size_t eligible = 0;
    for (KeyFrameId n : map.best_covisible(kf.id, options.verify_candidates)) {
      if (match->verified_neighbours >= options.verify_keyframes) break;
      if (from_keyframe.to(n) >= from_loop.to(n)) continue;
      const auto neighbour = map.keyframe(n);
      if (!neighbour || !neighbour->features) continue;
      ++eligible;
      const cubemap::Similarity3d corrected =
          cubemap::Similarity3d(neighbour->cam_from_world * kf.cam_from_world.inverse()) *
          match->corrected_cam_from_world;
      Frame seen(neighbour->frame_index, neighbour->timestamp, neighbour->features);
      const size_t found = search_by_projection(seen, corrected.rigid_pose(), map,
                                                match->loop_side_points, rig, options.search);
      match->neighbour_matches.push_back(found);
      match->verified_neighbours += found >= options.min_verify_matches;
    }
    // A merge has no drift bound to refuse a look-alike: all verify_keyframes must see it.
    const size_t needed =
        across_maps ? options.verify_keyframes : std::min(options.verify_keyframes, eligible);
    if (match->verified_neighbours < needed) return "not seen from neighbours";
  }
  match->keyframe = kf.id;
  match->loop_keyframe = candidate;
  match->loop_points = std::move(frame.points);
  return "";
}

}  // namespace

LoopMatchAttempt match_loop(const Map& map, const KeyframeDatabase& database, const Rig& rig,
                            KeyFrameId keyframe, const std::vector<KeyFrameId>& candidates,
                            const FeatureNoise& noise, const LoopMatchOptions& options,
                            uint64_t seed) {
  LoopMatchAttempt attempt;
  const auto kf = map.keyframe(keyframe);
  const auto words = database.words(keyframe);
  if (!kf || !kf->features || !words) {
    if (!candidates.empty()) attempt.rejections["gone"] += candidates.size();
    return attempt;
  }
  for (KeyFrameId c : candidates) {
    ++attempt.tried;
    LoopMatch match;
    const std::string reason =
        try_candidate(map, database, rig, *kf, *words, c, noise, options, seed, &match);
    if (reason.empty()) {
      attempt.match = std::move(match);
      return attempt;
    }
    ++attempt.rejections[reason];
  }
  return attempt;
}

}  // namespace cubemap_slam
