#include "cubemap/similarity_estimation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "cubemap/cube_face.h"

namespace cubemap {
namespace {

Similarity3d similarity(double scale, const Eigen::Vector3d& axis_angle, const Eigen::Vector3d& t) {
  const double angle = axis_angle.norm();
  return Similarity3d(scale, Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis_angle / angle)), t);
}

TEST(Similarity3d, ComposesInvertsAndGivesTheRigidPoseOfTheSameBearings) {
  const Similarity3d a =
      similarity(2.5, Eigen::Vector3d(0.3, -0.2, 0.9), Eigen::Vector3d(1, 2, -3));
  const Similarity3d b =
      similarity(0.3, Eigen::Vector3d(-1.2, 0.4, 0.1), Eigen::Vector3d(-2, 0, 5));
  const Eigen::Vector3d x(0.7, -1.1, 4.0);
  EXPECT_LT(((a * b) * x - a * (b * x)).norm(), 1e-12);
  EXPECT_LT((a.inverse() * (a * x) - x).norm(), 1e-12);
  const Similarity3d identity = a * a.inverse();
  EXPECT_NEAR(identity.scale, 1.0, 1e-12);
  EXPECT_LT(identity.translation.norm(), 1e-12);
  // The rigid pose of a similarity pose sees every point along the same bearing, 1 / s as far.
  const Rigid3d rigid = a.rigid_pose();
  EXPECT_LT(((rigid * x).normalized() - (a * x).normalized()).norm(), 1e-12);
  EXPECT_NEAR((rigid * x).norm() * a.scale, (a * x).norm(), 1e-9);
}

TEST(Similarity3d, UmeyamaRecoversAKnownSimilarityAtEveryScale) {
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0.0, 3.0);
  for (double scale : {0.2, 0.5, 1.0, 2.0, 5.0}) {
    const Similarity3d truth =
        similarity(scale, Eigen::Vector3d(0.4, 1.0, -0.3), Eigen::Vector3d(3, -1, 2));
    std::vector<Eigen::Vector3d> from, to;
    for (int i = 0; i < 20; ++i) {
      from.emplace_back(g(rng), g(rng), g(rng));
      to.push_back(truth * from.back());
    }
    const Similarity3d s = umeyama_alignment(from, to, true);
    EXPECT_NEAR(s.scale, scale, 1e-9 * scale);
    EXPECT_LT(s.rotation.angularDistance(truth.rotation), 1e-9);
    EXPECT_LT((s.translation - truth.translation).norm(), 1e-8);
  }
  const std::vector<Eigen::Vector3d> one = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                            Eigen::Vector3d::Zero()};
  EXPECT_THROW(umeyama_alignment(one, one, true), std::invalid_argument);
}

/// Points around camera 1 (every face), seen again by camera 2 = truth * camera 1 after two
/// separate reconstructions: each position carries depth noise, each measurement pixel noise;
/// a share of pairs gets camera 2's point from a different scene point.
std::vector<PointPair> pairs(const Similarity3d& cam2_from_cam1, const FaceViews& faces, size_t n,
                             double outlier_share, std::mt19937& rng, std::vector<char>* outlier) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> depth(2.0, 10.0), unit(0.0, 1.0);
  std::vector<PointPair> data;
  const auto measure = [&](const Eigen::Vector3d& in_cam) {
    BearingMeasurement m = measure_on_cube(in_cam.normalized());
    Eigen::Vector2d pixel;
    faces[m.face].project(in_cam, &pixel);
    pixel += 0.5 * Eigen::Vector2d(gauss(rng), gauss(rng));
    m.bearing = faces[m.face].unproject(pixel);
    return m;
  };
  while (data.size() < n) {
    const Eigen::Vector3d p1 =
        Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized() * depth(rng);
    const Eigen::Vector3d p2 = cam2_from_cam1 * p1;
    PointPair d;
    d.measurement1 = measure(p1);
    d.measurement2 = measure(p2);
    // Reconstructed positions: off along their rays by 1 %.
    d.point1 = p1 * (1.0 + 0.01 * gauss(rng));
    d.point2 = p2 * (1.0 + 0.01 * gauss(rng));
    const bool bad = unit(rng) < outlier_share;
    if (bad) {
      const Eigen::Vector3d other =
          Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized() * depth(rng);
      d.point2 = cam2_from_cam1 * other;
      d.measurement2 = measure(d.point2);
    }
    outlier->push_back(bad);
    data.push_back(d);
  }
  return data;
}

TEST(SimilarityEstimation, RecoversKnownSimilaritiesWithNoiseAndOutliersFromScale02To5) {
  const FaceViews faces = cube_face_views(CubeGeometry(418));
  std::mt19937 rng(5);
  for (double scale : {0.2, 0.6, 1.0, 2.5, 5.0}) {
    const Similarity3d truth =
        similarity(scale, Eigen::Vector3d(0.1, 2.0, 0.2), Eigen::Vector3d(1.5 * scale, -0.5, 0.8));
    std::vector<char> outlier;
    const std::vector<PointPair> data = pairs(truth, faces, 150, 0.4, rng, &outlier);
    SimilarityOptions options;
    options.ransac.seed = 3;
    const SimilarityResult r = estimate_similarity(data, faces, faces, options, 20);
    ASSERT_TRUE(r.success) << "scale " << scale;
    EXPECT_NEAR(r.cam2_from_cam1.scale / scale, 1.0, 0.02) << "scale " << scale;
    EXPECT_LT(r.cam2_from_cam1.rotation.angularDistance(truth.rotation), 0.01);
    EXPECT_LT((r.cam2_from_cam1.translation - truth.translation).norm(), 0.05 * (1 + scale));
    size_t outliers_taken = 0, inliers = 0;
    for (size_t i = 0; i < data.size(); ++i) {
      outliers_taken += outlier[i] && r.inliers[i];
      inliers += !outlier[i];
    }
    EXPECT_LE(outliers_taken, 2u);
    EXPECT_GT(r.num_inliers, inliers * 6 / 10) << "scale " << scale;
  }
}

// A loop closed where the camera stood before: the two cameras nearly coincide, so every
// scale reprojects alike and only the points' depths tell it. A quarter of the pairs are far
// points whose depth one reconstruction got wrong along the ray (3 to 15 times too far): they
// reproject perfectly under any scale and, left in, would set Umeyama's scale.
TEST(SimilarityEstimation, CamerasAtOnePlaceTakeTheScaleFromAgreeingDepthsNotFromFarPoints) {
  const FaceViews faces = cube_face_views(CubeGeometry(418));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> too_far(3.0, 15.0), unit(0.0, 1.0);
  for (double scale : {0.8, 1.0, 1.3}) {
    const Similarity3d truth =
        similarity(scale, Eigen::Vector3d(0.0, 0.3, 0.05), Eigen::Vector3d(0.05, 0.0, -0.03));
    std::vector<char> outlier;
    std::vector<PointPair> data = pairs(truth, faces, 200, 0.0, rng, &outlier);
    std::vector<char> wrong_depth(data.size(), 0);
    for (size_t i = 0; i < data.size(); ++i) {
      if (unit(rng) >= 0.25) continue;
      data[i].point2 *= too_far(rng);
      wrong_depth[i] = 1;
    }
    SimilarityOptions options;
    options.ransac.seed = 4;
    const SimilarityResult r = estimate_similarity(data, faces, faces, options, 20);
    ASSERT_TRUE(r.success) << "scale " << scale;
    EXPECT_NEAR(r.cam2_from_cam1.scale / scale, 1.0, 0.03) << "scale " << scale;
    size_t wrong_taken = 0;
    for (size_t i = 0; i < data.size(); ++i) wrong_taken += wrong_depth[i] && r.inliers[i];
    EXPECT_EQ(wrong_taken, 0u) << "scale " << scale;
  }
}

// Two reconstructions in one metric unit (maps a rig made metric) with 5 % depth noise, over
// ten draws: the free scale picks up up to 3 % of the noise, the fixed one is 1 and its
// motion is as good.
TEST(SimilarityEstimation, AFixedScaleGivesTheRigidMotionOfTwoMetricReconstructions) {
  const FaceViews faces = cube_face_views(CubeGeometry(418));
  std::mt19937 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const Similarity3d truth =
      similarity(1.0, Eigen::Vector3d(0.2, -1.1, 0.1), Eigen::Vector3d(0.6, 0.1, -0.9));
  double worst_free_scale = 0.0, worst_rotation = 0.0, worst_translation = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    std::vector<char> outlier;
    std::vector<PointPair> data = pairs(truth, faces, 100, 0.3, rng, &outlier);
    for (PointPair& d : data) d.point2 *= 1.0 + 0.05 * gauss(rng);
    SimilarityOptions options;
    options.ransac.seed = 10 + trial;
    const SimilarityResult free = estimate_similarity(data, faces, faces, options, 20);
    options.fix_scale = true;
    const SimilarityResult fixed = estimate_similarity(data, faces, faces, options, 20);
    ASSERT_TRUE(free.success && fixed.success) << "trial " << trial;
    EXPECT_EQ(fixed.cam2_from_cam1.scale, 1.0);
    worst_free_scale = std::max(worst_free_scale, std::abs(free.cam2_from_cam1.scale - 1.0));
    worst_rotation =
        std::max(worst_rotation, fixed.cam2_from_cam1.rotation.angularDistance(truth.rotation));
    worst_translation =
        std::max(worst_translation, (fixed.cam2_from_cam1.translation - truth.translation).norm());
    size_t outliers_taken = 0;
    for (size_t i = 0; i < data.size(); ++i) outliers_taken += outlier[i] && fixed.inliers[i];
    EXPECT_LE(outliers_taken, 1u) << "trial " << trial;
  }
  EXPECT_GT(worst_free_scale, 0.01);    // measured: 0.033 (the free scale's worst error)
  EXPECT_LT(worst_rotation, 0.026);     // measured: 0.0086 rad (free: 0.0039)
  EXPECT_LT(worst_translation, 0.166);  // measured: 0.055 (free: 0.055)
}

TEST(SimilarityEstimation, TooFewOrOnlyWrongPairsGiveNoSimilarity) {
  const FaceViews faces = cube_face_views(CubeGeometry(418));
  std::mt19937 rng(2);
  std::vector<char> outlier;
  const Similarity3d truth =
      similarity(1.0, Eigen::Vector3d(0.0, 0.5, 0.0), Eigen::Vector3d(1, 0, 0));
  const std::vector<PointPair> few = pairs(truth, faces, 2, 0.0, rng, &outlier);
  EXPECT_FALSE(estimate_similarity(few, faces, faces).success);
  const std::vector<PointPair> wrong = pairs(truth, faces, 100, 1.0, rng, &outlier);
  EXPECT_FALSE(estimate_similarity(wrong, faces, faces, {}, 20).success);
}

}  // namespace
}  // namespace cubemap
