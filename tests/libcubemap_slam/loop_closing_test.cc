// Loop closing's geometry: Sim(3) refinement, the Sim(3) pose graph, map corrections.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/cube_face.h"
#include "cubemap_slam/loop/loop_correction.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/optim/pose_graph.h"
#include "cubemap_slam/optim/similarity_refinement.h"

namespace cubemap_slam {
namespace {

using cubemap::Rigid3d;
using cubemap::Similarity3d;

Eigen::Quaterniond rotation(const Eigen::Vector3d& axis_angle) {
  const double angle = axis_angle.norm();
  if (angle == 0.0) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis_angle / angle));
}

// The scenes below take one draw per statement, so that every compiler makes the same ones
// (in the order GCC gave the draws when they were the arguments of one call).
Eigen::Vector3d gaussian_vector(std::normal_distribution<double>& g, std::mt19937& rng) {
  const double z = g(rng), y = g(rng), x = g(rng);
  return Eigen::Vector3d(x, y, z);
}

// The feature of a camera-frame point on the cube face it falls on, with pixel noise.
FaceObservation observe(const Eigen::Vector3d& in_cam, const cubemap::FaceViews& faces,
                        std::mt19937& rng, double noise_px) {
  std::normal_distribution<double> g(0.0, 1.0);
  const cubemap::BearingMeasurement m = cubemap::measure_on_cube(in_cam.normalized());
  FaceObservation o;
  o.face = faces[m.face];
  o.face.project(in_cam, &o.pixel);
  const double dy = g(rng), dx = g(rng);
  o.pixel += noise_px * Eigen::Vector2d(dx, dy);
  o.bearing = o.face.unproject(o.pixel);
  return o;
}

// n points at depth in [near, far] around keyframe 1, seen again from keyframe 2 = truth *
// keyframe 1, both features with 0.5 px noise; keyframe 2's position off along its ray by
// depth_noise (relative, gaussian; none at 0).
std::vector<SimilarityMatch> matched_points(const Similarity3d& truth,
                                            const cubemap::FaceViews& faces, int n, double near,
                                            double far, double depth_noise, std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> depth(near, far);
  std::vector<SimilarityMatch> matches;
  for (int i = 0; i < n; ++i) {
    SimilarityMatch m;
    const double distance = depth(rng);
    m.point1 = gaussian_vector(g, rng).normalized() * distance;
    m.point2 = truth * m.point1;
    m.observation1 = observe(m.point1, faces, rng, 0.5);
    m.observation2 = observe(m.point2, faces, rng, 0.5);
    if (depth_noise > 0.0) m.point2 *= 1.0 + depth_noise * g(rng);
    matches.push_back(m);
  }
  return matches;
}

TEST(SimilarityRefinement, ConvergesFromAPerturbedStartAndFlagsOutliers) {
  const cubemap::FaceViews faces = cubemap::cube_face_views(cubemap::CubeGeometry(418));
  std::mt19937 rng(11);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> depth(2.0, 12.0), unit(0.0, 1.0);
  for (double scale : {0.3, 1.0, 3.0}) {
    const Similarity3d truth(scale, rotation(Eigen::Vector3d(0.1, 1.2, -0.1)),
                             Eigen::Vector3d(0.8, -0.2, 1.5));
    std::vector<SimilarityMatch> matches;
    std::vector<char> outlier;
    for (int i = 0; i < 120; ++i) {
      SimilarityMatch m;
      const double distance = depth(rng);
      m.point1 = gaussian_vector(g, rng).normalized() * distance;
      m.point2 = truth * m.point1;
      const bool bad = unit(rng) < 0.2;
      m.observation1 = observe(m.point1, faces, rng, 0.5);
      m.observation2 = observe(bad ? gaussian_vector(g, rng) : m.point2, faces, rng, 0.5);
      matches.push_back(m);
      outlier.push_back(bad);
    }
    // Start 5 degrees, 10 % of scale and 0.3 units of translation off.
    const Similarity3d start(scale * 1.1,
                             rotation(Eigen::Vector3d(0.05, 0.05, 0.03)) * truth.rotation,
                             truth.translation + Eigen::Vector3d(0.3, -0.2, 0.1));
    const SimilarityRefinementResult at_truth = refine_similarity(truth, matches);
    EXPECT_GT(at_truth.num_inliers, 80u);
    const SimilarityRefinementResult r = refine_similarity(start, matches);
    ASSERT_TRUE(r.success) << r.num_inliers;
    EXPECT_NEAR(r.cam2_from_cam1.scale / scale, 1.0, 0.01) << "scale " << scale;
    EXPECT_LT(r.cam2_from_cam1.rotation.angularDistance(truth.rotation), 2e-3);
    EXPECT_LT((r.cam2_from_cam1.translation - truth.translation).norm(), 0.02 * (1 + scale));
    size_t wrong = 0;
    for (size_t i = 0; i < matches.size(); ++i) wrong += r.inliers[i] == outlier[i];
    EXPECT_LE(wrong, 3u) << "scale " << scale;
  }
}

// Keyframes of two metric maps with 5 % depth noise: from a start 10 % off in scale, the
// rigid refinement drops the scale and converges on the motion; the free one takes part of
// the depths' noise as scale.
TEST(SimilarityRefinement, AFixedScaleStaysOneAndTheMotionConverges) {
  const cubemap::FaceViews faces = cubemap::cube_face_views(cubemap::CubeGeometry(418));
  std::mt19937 rng(21);
  const Similarity3d truth(1.0, rotation(Eigen::Vector3d(0.1, -0.8, 0.0)),
                           Eigen::Vector3d(0.5, 0.1, 1.0));
  const std::vector<SimilarityMatch> matches =
      matched_points(truth, faces, 100, 2.0, 12.0, 0.05, rng);
  const Similarity3d start(1.1, rotation(Eigen::Vector3d(0.03, 0.02, -0.02)) * truth.rotation,
                           truth.translation + Eigen::Vector3d(0.1, -0.1, 0.05));
  SimilarityRefinementOptions rigid;
  rigid.fix_scale = true;
  const SimilarityRefinementResult r = refine_similarity(start, matches, rigid);
  ASSERT_TRUE(r.success);
  EXPECT_EQ(r.cam2_from_cam1.scale, 1.0);
  EXPECT_GE(r.num_inliers, 70u);  // measured: 85 (the depth noise moves some 2-D errors out)
  EXPECT_LT(r.cam2_from_cam1.rotation.angularDistance(truth.rotation), 3.4e-4);  // 1.1e-4 rad
  EXPECT_LT((r.cam2_from_cam1.translation - truth.translation).norm(), 4.5e-3);  // 1.5e-3
  const SimilarityRefinementResult free = refine_similarity(start, matches);
  ASSERT_TRUE(free.success);
  EXPECT_GT(std::abs(free.cam2_from_cam1.scale - 1.0), 1e-3);  // measured: 3.6e-3
}

// Two keyframes at nearly one place (a loop closed where the camera stood before): a
// similarity ten times off in scale reprojects every match as well as the true one, and
// only the points' depths show it is wrong.
TEST(SimilarityRefinement, AScaleTheReprojectionsCannotSeeIsCaughtByTheDepths) {
  const cubemap::FaceViews faces = cubemap::cube_face_views(cubemap::CubeGeometry(418));
  std::mt19937 rng(12);
  const Similarity3d truth(1.0, rotation(Eigen::Vector3d(0.0, 0.4, 0.0)),
                           Eigen::Vector3d(0.02, 0.0, -0.01));
  const std::vector<SimilarityMatch> matches =
      matched_points(truth, faces, 150, 4.0, 30.0, 0.0, rng);
  // With the reprojections alone, the scale wanders off even from the truth, and ten times
  // the scale passes every match.
  SimilarityRefinementOptions reprojection_only;
  reprojection_only.depth_sigma = 0.0;
  reprojection_only.max_depth_ratio = 1e9;
  EXPECT_GT(std::abs(refine_similarity(truth, matches, reprojection_only).cam2_from_cam1.scale - 1),
            0.05);
  const Similarity3d ten_times(10.0, truth.rotation, truth.translation);
  SimilarityRefinementOptions no_refinement = reprojection_only;
  no_refinement.rounds = 0;
  EXPECT_EQ(refine_similarity(ten_times, matches, no_refinement).num_inliers, 150u);
  // The depths keep it, and flag the wrong scale's matches.
  no_refinement.max_depth_ratio = SimilarityRefinementOptions().max_depth_ratio;
  EXPECT_EQ(refine_similarity(ten_times, matches, no_refinement).num_inliers, 0u);
  for (const Similarity3d& start : {truth, ten_times}) {
    const SimilarityRefinementResult r = refine_similarity(start, matches);
    EXPECT_GT(r.num_inliers, 140u) << "from scale " << start.scale;
    EXPECT_NEAR(r.cam2_from_cam1.scale, 1.0, 0.01) << "from scale " << start.scale;
  }
}

TEST(PoseGraph, ResidualIsZeroWhereTheEdgeHolds) {
  const Similarity3d a(1.5, rotation(Eigen::Vector3d(0.2, 0.1, 0.0)), Eigen::Vector3d(1, 2, 3));
  const Similarity3d b(0.7, rotation(Eigen::Vector3d(-0.3, 0.4, 0.2)), Eigen::Vector3d(-1, 0, 2));
  PoseGraphEdge e;
  e.to_from_from = b * a.inverse();
  EXPECT_LT(pose_graph_residual(e, a, b).norm(), 1e-12);
  e.to_from_from.translation.x() += 0.1;
  EXPECT_NEAR(pose_graph_residual(e, a, b).segment<3>(3).norm(), 0.1, 1e-9);
}

// A loop of keyframes around a 20 m circle, tracked with 1 % scale drift per keyframe and a
// rotation drift, closed by one loop edge (the similarity loop closing measures): the
// optimised graph puts every keyframe back within 1 % of the path.
TEST(PoseGraph, SimilarityChainWithDriftIsPulledBackByOneLoopEdge) {
  const int n = 60;
  const double radius = 10.0;
  std::vector<Rigid3d> truth;  // cam_from_world, camera looking along the circle
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    const Eigen::Vector3d centre(radius * std::cos(a), radius * std::sin(a), 0.0);
    const Eigen::Quaterniond world_from_cam =
        rotation(Eigen::Vector3d(0, 0, a + M_PI / 2)) * rotation(Eigen::Vector3d(-M_PI / 2, 0, 0));
    truth.push_back(Rigid3d(world_from_cam, centre).inverse());
  }
  // Drifting estimate: each step's motion with its translation scaled by the map's local
  // scale (1.01^-i) and a small rotation error.
  std::vector<Rigid3d> estimate = {truth[0]};
  std::vector<double> local_scale = {1.0};
  for (int i = 1; i < n; ++i) {
    Rigid3d step = truth[i] * truth[i - 1].inverse();
    local_scale.push_back(local_scale.back() / 1.01);
    step.translation *= local_scale.back();
    step.rotation = rotation(Eigen::Vector3d(0.004, -0.003, 0.002)) * step.rotation;
    estimate.push_back(step * estimate.back());
  }
  PoseGraph graph;
  for (int i = 0; i < n; ++i) {
    graph.poses.emplace_back(estimate[i]);
    graph.fixed.push_back(i == 0);
  }
  for (int i = 1; i < n; ++i)
    graph.edges.push_back({i - 1, i, graph.poses[i] * graph.poses[i - 1].inverse(), 1.0});
  // The loop: keyframe n-1 seen from keyframe 0, as the Sim(3) between their two
  // reconstructions gives it (keyframe n-1's frame in its own, drifted scale).
  const Rigid3d true_relative = truth[n - 1] * truth[0].inverse();
  graph.edges.push_back({0, n - 1,
                         Similarity3d(local_scale.back(), true_relative.rotation,
                                      local_scale.back() * true_relative.translation),
                         1.0});
  const double path = 2 * M_PI * radius * (n - 1) / n;
  const auto rms_error = [&](const std::vector<Similarity3d>& poses) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d c = poses[i].inverse().translation;
      sum += (c - truth[i].inverse().translation).squaredNorm();
    }
    return std::sqrt(sum / n);
  };
  const double before = rms_error(graph.poses);
  EXPECT_GT(before, 0.05 * path);
  const PoseGraphResult r = optimize_pose_graph(graph);
  ASSERT_TRUE(r.success);
  EXPECT_LT(r.final_cost, r.initial_cost);
  EXPECT_LT(rms_error(graph.poses), 0.01 * path) << "before: " << before;
  // The scale drift is undone: the last keyframe's scale is the map's local scale there.
  EXPECT_NEAR(graph.poses[n - 1].scale / local_scale.back(), 1.0, 0.05);
}

std::shared_ptr<const FrameFeatures> features(size_t n) {
  std::vector<FaceKeypoint> keypoints(n);
  cv::Mat descriptors(static_cast<int>(n), 32, CV_8UC1, cv::Scalar(0));
  return std::make_shared<FrameFeatures>(std::move(keypoints), descriptors, 6, 100);
}

TEST(MapCorrection, MovesKeyframesPointsAndWhatWasAddedMeanwhile) {
  Map map;
  const Rigid3d pose_a(rotation(Eigen::Vector3d(0, 0.3, 0)), Eigen::Vector3d(1, 0, 0));
  const Rigid3d pose_b(rotation(Eigen::Vector3d(0, 0.5, 0)), Eigen::Vector3d(0, 1, 0));
  const KeyFrameId a = map.add_keyframe(0, 0.0, pose_a, features(10));
  const KeyFrameId b = map.add_keyframe(1, 1.0, pose_b, features(10));
  const MapPointId pa = map.add_map_point(Eigen::Vector3d(0.5, 0.2, 4.0), a);
  map.add_observation(pa, a, 0);
  const MapPointId pb = map.add_map_point(Eigen::Vector3d(-0.5, 0.1, 3.0), b);
  map.add_observation(pb, b, 0);
  map.add_observation(pb, a, 1);
  // Added "after the snapshot": keyframe c, child of b, and its point.
  const Rigid3d pose_c(rotation(Eigen::Vector3d(0.1, 0.5, 0)), Eigen::Vector3d(0.2, 1, -0.5));
  const KeyFrameId c = map.add_keyframe(2, 2.0, pose_c, features(10));
  map.add_observation(pb, c, 1);
  const MapPointId shared = map.add_map_point(Eigen::Vector3d(0, 0, 6), b);
  map.add_observation(shared, b, 2);
  map.add_observation(shared, c, 2);
  map.update_connections(c, 1);  // parent: b, which it shares most with
  ASSERT_EQ(map.keyframe(c)->parent, b);
  const MapPointId pc = map.add_map_point(Eigen::Vector3d(0.3, -0.2, 5.0), c);
  map.add_observation(pc, c, 0);

  // b moves by a similarity of scale 2 (distances in its frame halve); a holds.
  const Similarity3d s(2.0, rotation(Eigen::Vector3d(0.05, 0.2, 0)),
                       Eigen::Vector3d(0.3, -0.4, 0.2));
  MapCorrection correction;
  correction.keyframes[b] = {pose_b, s.rigid_pose(), s.scale};
  correction.snapshot_newest = b;
  const Eigen::Vector3d pc_in_c = pose_c * map.map_point(pc)->position;
  const Eigen::Vector3d pb_in_b = pose_b * map.map_point(pb)->position;
  const uint64_t corrections = map.corrections();
  EXPECT_EQ(map.apply_correction(correction), 2u);  // b and its child c
  EXPECT_EQ(map.corrections(), corrections + 1);
  EXPECT_LT((map.keyframe(a)->cam_from_world.translation - pose_a.translation).norm(), 1e-12);
  // b's point lies where the similarity puts it: s * p' = b's old view of it.
  EXPECT_LT((s * map.map_point(pb)->position - pb_in_b).norm(), 1e-9);
  // c keeps its pose relative to b, its translation in b's new scale, and its point follows.
  const Rigid3d c_now = map.keyframe(c)->cam_from_world;
  const Rigid3d relative_before = pose_c * pose_b.inverse();
  const Rigid3d relative_after = c_now * map.keyframe(b)->cam_from_world.inverse();
  EXPECT_LT(relative_before.rotation.angularDistance(relative_after.rotation), 1e-9);
  EXPECT_LT((relative_before.translation / 2.0 - relative_after.translation).norm(), 1e-9);
  EXPECT_LT((c_now * map.map_point(pc)->position - pc_in_c / 2.0).norm(), 1e-9);
  EXPECT_DOUBLE_EQ(map.keyframe(b)->scale, 2.0);
  EXPECT_DOUBLE_EQ(map.keyframe(c)->scale, 2.0);
  EXPECT_DOUBLE_EQ(map.keyframe(a)->scale, 1.0);

  // A removed keyframe follows its parent through later corrections, scale included.
  const Rigid3d c_relative =
      map.keyframe(c)->cam_from_world * map.keyframe(b)->cam_from_world.inverse();
  map.remove_keyframe(c);
  MapCorrection again;
  const Rigid3d b_now = map.keyframe(b)->cam_from_world;
  again.keyframes[b] = {b_now,
                        Rigid3d(b_now.rotation, b_now.translation + Eigen::Vector3d(1, 0, 0)), 3.0};
  map.apply_correction(again);
  const auto placed = map.keyframe_placement(c);
  ASSERT_TRUE(placed);
  EXPECT_DOUBLE_EQ(placed->scale, 6.0);
  const Rigid3d c_relative_now = placed->cam_from_world * map.keyframe(b)->cam_from_world.inverse();
  EXPECT_LT((c_relative_now.translation - c_relative.translation / 3.0).norm(), 1e-9);
  EXPECT_LT(c_relative_now.rotation.angularDistance(c_relative.rotation), 1e-9);
  // a's own point did not move.
  EXPECT_LT((map.map_point(pa)->position - Eigen::Vector3d(0.5, 0.2, 4.0)).norm(), 1e-12);

  // Explicit positions win; ids gone are skipped.
  MapCorrection explicit_points;
  explicit_points.points[pa] = Eigen::Vector3d(9, 9, 9);
  explicit_points.keyframes[999] = {};
  EXPECT_EQ(map.apply_correction(explicit_points), 0u);
  EXPECT_EQ(map.map_point(pa)->position, Eigen::Vector3d(9, 9, 9));
}

TEST(EssentialGraph, HoldsTheLoopKeyframeAndMeasuresOldEdgesFromUncorrectedPoses) {
  std::vector<KeyframeNode> nodes(4);
  for (KeyFrameId i = 0; i < 4; ++i) {
    nodes[i].id = i;
    nodes[i].cam_from_world =
        Rigid3d(Eigen::Quaterniond::Identity(), Eigen::Vector3d(-1.0 * i, 0, 0));
    if (i > 0) nodes[i].parent = i - 1;
  }
  nodes[0].covisibility[3] = 150;  // strong enough
  nodes[1].covisibility[3] = 20;   // too weak
  std::map<KeyFrameId, Similarity3d> start = {
      {3, Similarity3d(1.1, Eigen::Quaterniond::Identity(), Eigen::Vector3d(-2.0, 0, 0))}};
  std::map<KeyFrameId, Rigid3d> measured;
  for (const KeyframeNode& n : nodes) measured[n.id] = n.cam_from_world;
  const EssentialGraph eg = build_essential_graph(nodes, start, measured, {{0, 3}}, 0, 100);
  EXPECT_EQ(eg.graph.edges.size(), 4u);  // loop link 0-3 (once), tree 0-1, 1-2, 2-3
  EXPECT_TRUE(eg.graph.fixed[0]);
  EXPECT_NEAR(eg.graph.poses[3].scale, 1.1, 1e-12);
  // The loop link is measured from the start poses, the tree edge 2-3 from the old ones.
  // Each edge is found whichever way it was written (an edge read backwards is the inverse).
  const auto edge = [&](int from, int to) -> std::optional<Similarity3d> {
    for (const PoseGraphEdge& e : eg.graph.edges) {
      if (e.from == from && e.to == to) return e.to_from_from;
      if (e.from == to && e.to == from) return e.to_from_from.inverse();
    }
    return std::nullopt;
  };
  const std::optional<Similarity3d> loop_link = edge(0, 3), tree_edge = edge(2, 3);
  ASSERT_TRUE(loop_link.has_value());
  ASSERT_TRUE(tree_edge.has_value());
  EXPECT_NEAR(loop_link->scale, 1.1, 1e-12);
  EXPECT_NEAR(tree_edge->translation.x(), -1.0, 1e-12);
  EXPECT_NEAR(tree_edge->scale, 1.0, 1e-12);
  for (const auto& [from, to] : {std::pair{0, 1}, std::pair{1, 2}})
    EXPECT_TRUE(edge(from, to).has_value()) << from << "-" << to;

  // Links a joined revisit made before the loop are left out where the caller says so; the
  // new links across the loop stay.
  nodes[1].covisibility[3] = 150;
  const auto spans = [](KeyFrameId a, KeyFrameId b) { return std::max(a, b) - std::min(a, b) > 1; };
  const EssentialGraph without =
      build_essential_graph(nodes, start, measured, {{0, 3}}, 0, 100, spans);
  EXPECT_EQ(without.graph.edges.size(), 4u);  // loop link 0-3, tree 0-1, 1-2, 2-3; not 1-3
  const EssentialGraph with = build_essential_graph(nodes, start, measured, {{0, 3}}, 0, 100);
  EXPECT_EQ(with.graph.edges.size(), 5u);  // and 1-3
}

}  // namespace
}  // namespace cubemap_slam
