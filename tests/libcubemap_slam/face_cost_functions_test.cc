#include "cubemap_slam/optim/face_cost_functions.h"

#include <gtest/gtest.h>

#include <memory>
#include <random>

#include "cubemap/cube_face.h"
#include "cubemap_slam/optim/pose_manifold.h"

namespace cubemap_slam {
namespace {

struct State {
  double pose[7];
  double point[3];
  FaceObservation observation;
};

// A random pose with a large rotation and a point that lands on `face` (measured with an
// offset, so residuals are not zero).
State random_state(std::mt19937& rng, cubemap::CubeFace face) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> pixel(40.0, 610.0);
  const cubemap::CubeGeometry cube(650);
  State s;
  const Eigen::Quaterniond q =
      Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
  const cubemap::Rigid3d cam_from_world(q, Eigen::Vector3d(normal(rng), normal(rng), normal(rng)));
  pose_to_parameters(cam_from_world, s.pose);
  const cubemap::FacePoint fp{face, Eigen::Vector2d(pixel(rng), pixel(rng))};
  const Eigen::Vector3d in_cam = (2.0 + 5.0 * std::abs(normal(rng))) * cube.to_bearing(fp);
  Eigen::Map<Eigen::Vector3d> point(s.point);
  point = cam_from_world.inverse() * in_cam;
  s.observation.face = cube.face_view(face);
  s.observation.pixel = fp.pixel + Eigen::Vector2d(normal(rng), normal(rng));
  s.observation.bearing = cube.to_bearing({face, s.observation.pixel});
  s.observation.sigma_px = 1.2;
  return s;
}

// Tangent-space Jacobian of a cost (pose 7 with PoseManifold, point 3) from its ambient one.
void tangent_jacobians(ceres::CostFunction& cost, const State& s, int dim, Eigen::MatrixXd* j_pose,
                       Eigen::MatrixXd* j_point) {
  Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor> ambient(dim, 7);
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> jp(dim, 3);
  std::vector<double> residual(dim);
  const double* parameters[2] = {s.pose, s.point};
  double* jacobians[2] = {ambient.data(), jp.data()};
  ASSERT_TRUE(cost.Evaluate(parameters, residual.data(), jacobians));
  Eigen::Matrix<double, 7, 6, Eigen::RowMajor> plus;
  PoseManifold().PlusJacobian(s.pose, plus.data());
  *j_pose = ambient * plus;
  *j_point = jp;
}

// Central differences of the residual along the manifold.
template <typename Cost>
void numeric_jacobians(const Cost& cost, const State& s, int dim, Eigen::MatrixXd* j_pose,
                       Eigen::MatrixXd* j_point) {
  const double h = 1e-6;
  const PoseManifold manifold;
  *j_pose = Eigen::MatrixXd(dim, 6);
  *j_point = Eigen::MatrixXd(dim, 3);
  auto residual = [&](const double* pose, const double* point) {
    std::vector<double> r(dim);
    const double* parameters[2] = {pose, point};
    EXPECT_TRUE(cost.Evaluate(parameters, r.data(), nullptr));
    return Eigen::Map<Eigen::VectorXd>(r.data(), dim).eval();
  };
  for (int k = 0; k < 6; ++k) {
    double delta[6] = {0, 0, 0, 0, 0, 0}, plus[7], minus[7];
    delta[k] = h;
    manifold.Plus(s.pose, delta, plus);
    delta[k] = -h;
    manifold.Plus(s.pose, delta, minus);
    j_pose->col(k) = (residual(plus, s.point) - residual(minus, s.point)) / (2 * h);
  }
  for (int k = 0; k < 3; ++k) {
    double plus[3] = {s.point[0], s.point[1], s.point[2]},
           minus[3] = {s.point[0], s.point[1], s.point[2]};
    plus[k] += h;
    minus[k] -= h;
    j_point->col(k) = (residual(s.pose, plus) - residual(s.pose, minus)) / (2 * h);
  }
}

double relative_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(1.0, b.norm());
}

TEST(FaceReprojectionCost, AnalyticJacobiansMatchAutodiffAndThePapersFormulas) {
  std::mt19937 rng(11);
  for (cubemap::CubeFace face : cubemap::kAllCubeFaces) {
    for (int trial = 0; trial < 20; ++trial) {
      const State s = random_state(rng, face);
      FaceReprojectionCost analytic(s.observation);
      ceres::AutoDiffCostFunction<FaceReprojectionFunctor, 2, 7, 3> autodiff(
          new FaceReprojectionFunctor(s.observation));
      Eigen::MatrixXd a_pose, a_point, d_pose, d_point, n_pose, n_point;
      tangent_jacobians(analytic, s, 2, &a_pose, &a_point);
      tangent_jacobians(autodiff, s, 2, &d_pose, &d_point);
      numeric_jacobians(analytic, s, 2, &n_pose, &n_point);
      EXPECT_LT(relative_difference(a_pose, d_pose), 1e-6) << cubemap::face_name(face);
      EXPECT_LT(relative_difference(a_point, d_point), 1e-6);
      EXPECT_LT(relative_difference(a_pose, n_pose), 1e-5);
      EXPECT_LT(relative_difference(a_point, n_point), 1e-5);
      // The paper's J_xi = du/dP1 R_CiB [-P2^, I] and J_p = du/dP1 R_CiB R_BW.
      Eigen::Matrix<double, 2, 6> j_xi;
      Eigen::Matrix<double, 2, 3> j_p;
      ASSERT_TRUE(analytic.tangent_jacobians(s.pose, s.point, &j_xi, &j_p));
      EXPECT_LT(relative_difference(a_pose, j_xi), 1e-9);
      EXPECT_LT(relative_difference(a_point, j_p), 1e-9);
      // Residuals agree too.
      double r1[2], r2[2];
      const double* parameters[2] = {s.pose, s.point};
      ASSERT_TRUE(analytic.Evaluate(parameters, r1, nullptr));
      ASSERT_TRUE(autodiff.Evaluate(parameters, r2, nullptr));
      EXPECT_NEAR(r1[0], r2[0], 1e-9);
      EXPECT_NEAR(r1[1], r2[1], 1e-9);
    }
  }
}

// The tangent layout (what make_face_cost gives for r_u) is J_xi itself with a zero seventh
// column, and the tangent PoseManifold's Plus Jacobian keeps it: the product Ceres forms is the
// same tangent Jacobian as through the ambient layout and its PoseManifold.
TEST(FaceReprojectionCost, TangentLayoutIsTheTangentJacobianAndItsManifoldKeepsIt) {
  std::mt19937 rng(23);
  for (cubemap::CubeFace face : cubemap::kAllCubeFaces) {
    for (int trial = 0; trial < 5; ++trial) {
      const State s = random_state(rng, face);
      std::unique_ptr<ceres::CostFunction> tangent(
          make_face_cost(ResidualMetric::kReprojection, s.observation));
      FaceReprojectionCost ambient(s.observation, PoseJacobian::kAmbient);
      Eigen::Matrix<double, 2, 7, Eigen::RowMajor> j_tangent;
      Eigen::Matrix<double, 2, 3, Eigen::RowMajor> j_point;
      double r_tangent[2];
      const double* parameters[2] = {s.pose, s.point};
      double* jacobians[2] = {j_tangent.data(), j_point.data()};
      ASSERT_TRUE(tangent->Evaluate(parameters, r_tangent, jacobians));
      Eigen::MatrixXd via_ambient, via_ambient_point;
      tangent_jacobians(ambient, s, 2, &via_ambient, &via_ambient_point);
      const std::unique_ptr<ceres::Manifold> manifold(
          make_pose_manifold(ResidualMetric::kReprojection));
      Eigen::Matrix<double, 7, 6, Eigen::RowMajor> plus;
      manifold->PlusJacobian(s.pose, plus.data());
      const Eigen::MatrixXd via_tangent = j_tangent * plus;
      EXPECT_LT(relative_difference(via_tangent, via_ambient), 1e-12) << cubemap::face_name(face);
      EXPECT_EQ(j_tangent.col(6).norm(), 0.0);
      EXPECT_LT(relative_difference(j_point, via_ambient_point), 1e-12);
      // Plus and Minus are PoseManifold's.
      double delta[6], a[7], b[7], back[6];
      for (double& d : delta) d = 0.2 * std::normal_distribution<double>()(rng);
      manifold->Plus(s.pose, delta, a);
      PoseManifold().Plus(s.pose, delta, b);
      for (int i = 0; i < 7; ++i) EXPECT_EQ(a[i], b[i]);
      manifold->Minus(a, s.pose, back);
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(back[i], delta[i], 1e-9);
    }
  }
  // The autodiff metrics keep the ambient layout.
  const std::unique_ptr<ceres::Manifold> other(make_pose_manifold(ResidualMetric::kTangent));
  const auto* pose_manifold = dynamic_cast<const PoseManifold*>(other.get());
  ASSERT_NE(pose_manifold, nullptr);
  EXPECT_EQ(pose_manifold->layout(), PoseJacobian::kAmbient);
}

TEST(FaceReprojectionCost, PoseOnlyVariantMatchesAndBehindTheFaceFails) {
  std::mt19937 rng(5);
  const State s = random_state(rng, cubemap::CubeFace::kLeft);
  FaceReprojectionPoseCost pose_only(s.observation,
                                     Eigen::Vector3d(s.point[0], s.point[1], s.point[2]));
  FaceReprojectionCost full(s.observation);
  double r_full[2], r_pose[2], j_full[14], j_point[6], j_pose[14];
  const double* full_parameters[2] = {s.pose, s.point};
  double* full_jacobians[2] = {j_full, j_point};
  const double* pose_parameters[1] = {s.pose};
  double* pose_jacobians[1] = {j_pose};
  ASSERT_TRUE(full.Evaluate(full_parameters, r_full, full_jacobians));
  ASSERT_TRUE(pose_only.Evaluate(pose_parameters, r_pose, pose_jacobians));
  for (int i = 0; i < 14; ++i) EXPECT_DOUBLE_EQ(j_full[i], j_pose[i]);
  EXPECT_DOUBLE_EQ(r_full[0], r_pose[0]);
  // Seen from the other side of the face: no evaluation.
  FaceObservation behind = s.observation;
  behind.face = cubemap::CubeGeometry(650).face_view(cubemap::CubeFace::kRight);
  FaceReprojectionCost wrong_face(behind);
  EXPECT_FALSE(wrong_face.Evaluate(full_parameters, r_full, nullptr));
}

template <ResidualMetric kMetric, int kDim>
void check_bearing_metric() {
  std::mt19937 rng(17);
  for (cubemap::CubeFace face : cubemap::kAllCubeFaces) {
    for (int trial = 0; trial < 5; ++trial) {
      const State s = random_state(rng, face);
      std::unique_ptr<ceres::CostFunction> cost(make_face_cost(kMetric, s.observation));
      Eigen::MatrixXd a_pose, a_point, n_pose, n_point;
      tangent_jacobians(*cost, s, kDim, &a_pose, &a_point);
      numeric_jacobians(*cost, s, kDim, &n_pose, &n_point);
      EXPECT_LT(relative_difference(a_pose, n_pose), 1e-5) << residual_metric_name(kMetric);
      EXPECT_LT(relative_difference(a_point, n_point), 1e-5) << residual_metric_name(kMetric);
    }
  }
  // Zero for an exact measurement.
  State s = random_state(rng, cubemap::CubeFace::kTop);
  const cubemap::Rigid3d pose = pose_from_parameters(s.pose);
  s.observation.bearing = (pose * Eigen::Vector3d(s.point[0], s.point[1], s.point[2])).normalized();
  std::unique_ptr<ceres::CostFunction> cost(make_face_cost(kMetric, s.observation));
  double residual[3] = {1, 1, 1};
  const double* parameters[2] = {s.pose, s.point};
  ASSERT_TRUE(cost->Evaluate(parameters, residual, nullptr));
  for (int i = 0; i < kDim; ++i) EXPECT_NEAR(residual[i], 0.0, 1e-6);
}

TEST(BearingMetrics, JacobiansMatchCentralDifferencesOnEveryFace) {
  check_bearing_metric<ResidualMetric::kAngle, 1>();
  check_bearing_metric<ResidualMetric::kOneMinusCos, 1>();
  check_bearing_metric<ResidualMetric::kTangent, 2>();
  check_bearing_metric<ResidualMetric::kVectorDifference, 3>();
  EXPECT_EQ(residual_metric_from_name("rt"), ResidualMetric::kTangent);
  EXPECT_FALSE(residual_metric_from_name("r?"));
}

TEST(PoseManifold, PlusMinusRoundTripAndJacobianIsTheDerivativeOfPlus) {
  std::mt19937 rng(2);
  std::normal_distribution<double> normal;
  const PoseManifold manifold;
  for (int trial = 0; trial < 20; ++trial) {
    double x[7], y[7], delta[6], back[6];
    pose_to_parameters(
        cubemap::Rigid3d(
            Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized(),
            Eigen::Vector3d(normal(rng), normal(rng), normal(rng))),
        x);
    for (double& d : delta) d = 0.3 * normal(rng);
    manifold.Plus(x, delta, y);
    manifold.Minus(y, x, back);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(back[i], delta[i], 1e-9);
    Eigen::Matrix<double, 7, 6, Eigen::RowMajor> analytic;
    manifold.PlusJacobian(x, analytic.data());
    for (int k = 0; k < 6; ++k) {
      double d[6] = {0, 0, 0, 0, 0, 0}, plus[7], minus[7];
      d[k] = 1e-6;
      manifold.Plus(x, d, plus);
      d[k] = -1e-6;
      manifold.Plus(x, d, minus);
      for (int i = 0; i < 7; ++i) EXPECT_NEAR(analytic(i, k), (plus[i] - minus[i]) / 2e-6, 1e-6);
    }
  }
}

TEST(FaceReprojectionSim3, AutodiffRunsAndIsZeroAtTheTruth) {
  const cubemap::CubeGeometry cube(650);
  const Eigen::Vector3d point_in_cam1(1.0, -0.5, 3.0);
  const double scale = 1.7;
  const Eigen::Quaterniond q(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitY()));
  const Eigen::Vector3d t(0.2, 0.1, -0.3);
  const Eigen::Vector3d in_cam2 = scale * (q * point_in_cam1) + t;
  FaceObservation o;
  const cubemap::FacePoint fp = cube.to_face(in_cam2.normalized());
  o.face = cube.face_view(fp.face);
  o.pixel = fp.pixel;
  std::unique_ptr<ceres::CostFunction> cost(FaceReprojectionSim3Functor::Create(o, point_in_cam1));
  const double sim3[7] = {q.x(), q.y(), q.z(), q.w(), t.x(), t.y(), t.z()};
  const double log_s = std::log(scale);
  const double* parameters[2] = {sim3, &log_s};
  double residual[2], j_sim3[14], j_scale[2];
  double* jacobians[2] = {j_sim3, j_scale};
  ASSERT_TRUE(cost->Evaluate(parameters, residual, jacobians));
  EXPECT_NEAR(residual[0], 0.0, 1e-9);
  EXPECT_NEAR(residual[1], 0.0, 1e-9);
  EXPECT_GT(std::abs(j_scale[0]) + std::abs(j_scale[1]), 1.0);
}

}  // namespace
}  // namespace cubemap_slam
