#pragma once

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cubemap/virtual_pinhole.h"
#include "cubemap_slam/optim/pose_manifold.h"
#include "cubemap_slam/optim/residual_metric.h"

namespace cubemap_slam {

/// A feature measured on one face: the face (a virtual pinhole sharing the camera centre),
/// the measured pixel on it, the unit bearing in the camera frame, and the pixel noise sigma
/// of its pyramid level. Residuals are divided by sigma (whitened).
struct FaceObservation {
  cubemap::VirtualPinhole face;
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  Eigen::Vector3d bearing = Eigen::Vector3d::UnitZ();
  double sigma_px = 1.0;
};

/// The pose block holds (qx, qy, qz, qw, tx, ty, tz) of cam_from_world (see PoseManifold).
template <typename T>
Eigen::Matrix<T, 3, 1> transform_point(const T* pose, const T* point) {
  const Eigen::Quaternion<T> q(pose[3], pose[0], pose[1], pose[2]);
  return q * Eigen::Matrix<T, 3, 1>(point[0], point[1], point[2]) +
         Eigen::Matrix<T, 3, 1>(pose[4], pose[5], pose[6]);
}

/// r_u, the paper's multi-pinhole reprojection error u = K R_CiB T_BW P: (projection - measured
/// pixel) / sigma on the measurement's face. Templated for ceres::Jet.
struct FaceReprojectionFunctor {
  explicit FaceReprojectionFunctor(const FaceObservation& o) : observation(o) {}
  template <typename T>
  bool operator()(const T* pose, const T* point, T* residual) const {
    const Eigen::Matrix<T, 3, 1> in_face =
        observation.face.face_from_cam.cast<T>() * transform_point(pose, point);
    if (!(in_face.z() > T(1e-9))) return false;
    const T f(observation.face.focal);
    residual[0] = (f * in_face.x() / in_face.z() + T(observation.face.principal_point.x()) -
                   T(observation.pixel.x())) /
                  T(observation.sigma_px);
    residual[1] = (f * in_face.y() / in_face.z() + T(observation.face.principal_point.y()) -
                   T(observation.pixel.y())) /
                  T(observation.sigma_px);
    return true;
  }
  FaceObservation observation;
};

/// r_u with analytic Jacobians. With P2 = T_BW P (camera), P1 = R_CiB P2 (face):
///   J_xi = du/dP1 R_CiB [-P2^, I]   (the paper's, w.r.t. the left perturbation of the pose)
///   J_p  = du/dP1 R_CiB R_BW
/// (the paper writes them for measured - projected, hence its minus sign). The pose block's
/// Jacobian is laid out as `layout` says (PoseJacobian, with the PoseManifold of the same
/// layout). Evaluate returns false for a point at or behind the
/// face plane.
class FaceReprojectionCost final : public ceres::SizedCostFunction<2, 7, 3> {
 public:
  explicit FaceReprojectionCost(const FaceObservation& observation,
                                PoseJacobian layout = PoseJacobian::kAmbient)
      : observation_(observation), layout_(layout) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

  /// The paper's J_xi (2 x 6) and J_p (2 x 3) at a pose and point, for tests and users.
  bool tangent_jacobians(const double* pose, const double* point, Eigen::Matrix<double, 2, 6>* j_xi,
                         Eigen::Matrix<double, 2, 3>* j_p) const;

 private:
  FaceObservation observation_;
  PoseJacobian layout_;
};

/// r_u for tracking: the point is fixed, only the pose moves (analytic, laid out as `layout`).
class FaceReprojectionPoseCost final : public ceres::SizedCostFunction<2, 7> {
 public:
  FaceReprojectionPoseCost(const FaceObservation& observation, const Eigen::Vector3d& point_world,
                           PoseJacobian layout = PoseJacobian::kAmbient)
      : full_(observation, layout), point_(point_world) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  FaceReprojectionCost full_;
  Eigen::Vector3d point_;
};

/// r_u for loop closing: a point of keyframe 1 (in its camera frame) mapped into keyframe 2 by
/// the similarity cam2_from_cam1 = (s, q, t): x2 = s R x1 + t. Parameters: (qx, qy, qz, qw,
/// tx, ty, tz) and log(s). Autodiff.
struct FaceReprojectionSim3Functor {
  FaceReprojectionSim3Functor(const FaceObservation& o, const Eigen::Vector3d& point_in_cam1)
      : observation(o), point(point_in_cam1) {}
  template <typename T>
  bool operator()(const T* sim3, const T* log_scale, T* residual) const {
    using std::exp;
    const Eigen::Quaternion<T> q(sim3[3], sim3[0], sim3[1], sim3[2]);
    const Eigen::Matrix<T, 3, 1> in_cam2 = exp(log_scale[0]) * (q * point.cast<T>()) +
                                           Eigen::Matrix<T, 3, 1>(sim3[4], sim3[5], sim3[6]);
    const T identity[7] = {T(0), T(0), T(0), T(1), T(0), T(0), T(0)};
    return FaceReprojectionFunctor(observation)(identity, in_cam2.data(), residual);
  }
  static ceres::CostFunction* Create(const FaceObservation& o,
                                     const Eigen::Vector3d& point_in_cam1) {
    return new ceres::AutoDiffCostFunction<FaceReprojectionSim3Functor, 2, 7, 1>(
        new FaceReprojectionSim3Functor(o, point_in_cam1));
  }
  FaceObservation observation;
  Eigen::Vector3d point;
};

/// The other direction of the same similarity: a point of keyframe 2 (in its camera frame)
/// mapped back into keyframe 1, x1 = R^T (x2 - t) / s, and reprojected on keyframe 1's face.
/// Same parameters as FaceReprojectionSim3Functor. Autodiff.
struct FaceReprojectionInverseSim3Functor {
  FaceReprojectionInverseSim3Functor(const FaceObservation& o, const Eigen::Vector3d& point_in_cam2)
      : observation(o), point(point_in_cam2) {}
  template <typename T>
  bool operator()(const T* sim3, const T* log_scale, T* residual) const {
    using std::exp;
    const Eigen::Quaternion<T> q(sim3[3], sim3[0], sim3[1], sim3[2]);
    const Eigen::Matrix<T, 3, 1> in_cam1 =
        (q.conjugate() * (point.cast<T>() - Eigen::Matrix<T, 3, 1>(sim3[4], sim3[5], sim3[6]))) *
        exp(-log_scale[0]);
    const T identity[7] = {T(0), T(0), T(0), T(1), T(0), T(0), T(0)};
    return FaceReprojectionFunctor(observation)(identity, in_cam1.data(), residual);
  }
  static ceres::CostFunction* Create(const FaceObservation& o,
                                     const Eigen::Vector3d& point_in_cam2) {
    return new ceres::AutoDiffCostFunction<FaceReprojectionInverseSim3Functor, 2, 7, 1>(
        new FaceReprojectionInverseSim3Functor(o, point_in_cam2));
  }
  FaceObservation observation;
  Eigen::Vector3d point;
};

/// The bearing metrics r_a1, r_a2, r_t, r_f (residuals over bearings, scaled by focal /
/// sigma of the measurement's face so that 1 is about one pixel of noise at the face centre).
template <ResidualMetric kMetric>
struct BearingResidualFunctor {
  explicit BearingResidualFunctor(const FaceObservation& o)
      : measured(o.bearing.normalized()), scale(o.face.focal / o.sigma_px) {
    // An orthonormal basis of the tangent plane at the measured bearing (for r_t).
    const Eigen::Vector3d helper =
        std::abs(measured.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    tangent_u = measured.cross(helper).normalized();
    tangent_v = measured.cross(tangent_u);
  }
  template <typename T>
  bool operator()(const T* pose, const T* point, T* residual) const {
    using std::atan2;
    using std::sqrt;
    const Eigen::Matrix<T, 3, 1> p = transform_point(pose, point);
    const T norm = p.norm();
    if (!(norm > T(1e-12))) return false;
    const Eigen::Matrix<T, 3, 1> predicted = p / norm;
    const Eigen::Matrix<T, 3, 1> f = measured.cast<T>();
    const T cosine = f.dot(predicted);
    if constexpr (kMetric == ResidualMetric::kAngle) {
      const T sine = sqrt(f.cross(predicted).squaredNorm() + T(1e-30));
      residual[0] = T(scale) * atan2(sine, cosine);
    } else if constexpr (kMetric == ResidualMetric::kOneMinusCos) {
      residual[0] = T(scale) * (T(1.0) - cosine);
    } else if constexpr (kMetric == ResidualMetric::kTangent) {
      if (!(cosine > T(1e-9))) return false;
      const Eigen::Matrix<T, 3, 1> on_plane = predicted / cosine;
      residual[0] = T(scale) * on_plane.dot(tangent_u.cast<T>());
      residual[1] = T(scale) * on_plane.dot(tangent_v.cast<T>());
    } else {
      static_assert(kMetric == ResidualMetric::kVectorDifference, "not a bearing metric");
      for (int i = 0; i < 3; ++i) residual[i] = T(scale) * (predicted(i) - f(i));
    }
    return true;
  }
  Eigen::Vector3d measured, tangent_u, tangent_v;
  double scale;
};

/// A cost of `metric` for a pose (7) and a point (3) block: analytic for r_u (Jacobian in the
/// tangent space), autodiff for the others. Its pose block takes make_pose_manifold(metric).
/// The caller owns the result (or hands it to a ceres::Problem).
ceres::CostFunction* make_face_cost(ResidualMetric metric, const FaceObservation& observation);

/// The same for a fixed point (pose block only).
ceres::CostFunction* make_face_pose_cost(ResidualMetric metric, const FaceObservation& observation,
                                         const Eigen::Vector3d& point_world);

/// The manifold of the pose block of make_face_cost's and make_face_pose_cost's costs of
/// `metric`: PoseManifold laid out as they are (kTangent for r_u, kAmbient for the autodiff
/// metrics). The caller owns the result (or hands it to a ceres::Problem).
ceres::Manifold* make_pose_manifold(ResidualMetric metric);

}  // namespace cubemap_slam
