#include "cubemap/triangulation.h"

#include "cubemap/epipolar.h"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>
#include <cmath>
#include <limits>

namespace cubemap {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Below this, the normal equations of multi-view triangulation are treated as singular
// (rays within about 0.06 degrees of parallel for unit bearings).
constexpr double kMinMultiviewEigenvalue = 1e-6;

double face_reprojection_error(const Eigen::Vector3d& point_in_cam, const BearingMeasurement& m,
                               const FaceViews& faces) {
  if (m.face < 0 || m.face >= static_cast<int>(faces.size())) return kInfinity;
  const VirtualPinhole& face = faces[m.face];
  Eigen::Vector2d projected, measured;
  if (!face.project(point_in_cam, &projected) || !face.project(m.bearing, &measured)) {
    return kInfinity;
  }
  return (projected - measured).norm();
}

Eigen::Vector3d linear_point(const Rigid3d& pose, const Eigen::Vector3d& b1,
                             const Eigen::Vector3d& b2) {
  Eigen::Matrix<double, 6, 4> a;
  Eigen::Matrix<double, 3, 4> p1 = Eigen::Matrix<double, 3, 4>::Zero();
  p1.leftCols<3>().setIdentity();
  Eigen::Matrix<double, 3, 4> p2;
  p2.leftCols<3>() = pose.rotation_matrix();
  p2.col(3) = pose.translation;
  a.topRows<3>() = skew(b1) * p1;
  a.bottomRows<3>() = skew(b2) * p2;
  const Eigen::Vector4d x =
      Eigen::JacobiSVD<Eigen::Matrix<double, 6, 4>>(a, Eigen::ComputeFullV).matrixV().col(3);
  if (std::abs(x(3)) < 1e-300) return x.head<3>() * 1e300;  // at infinity
  return x.head<3>() / x(3);
}

Eigen::Vector3d midpoint(const Rigid3d& pose, const Eigen::Vector3d& b1,
                         const Eigen::Vector3d& b2) {
  // Ray 1: lambda1 * b1. Ray 2 in frame 1: c2 + lambda2 * d2.
  const Eigen::Matrix3d rt = pose.rotation_matrix().transpose();
  const Eigen::Vector3d c2 = -(rt * pose.translation);
  const Eigen::Vector3d d2 = rt * b2;
  const double a = b1.dot(b1), b = b1.dot(d2), c = d2.dot(d2);
  const double d = b1.dot(c2), e = d2.dot(c2);
  const double det = a * c - b * b;
  if (std::abs(det) < 1e-15) return b1 * 1e12;  // parallel rays: the point is at infinity
  const double lambda1 = (d * c - b * e) / det;
  const double lambda2 = (d * b - a * e) / det;
  return 0.5 * (lambda1 * b1 + c2 + lambda2 * d2);
}

}  // namespace

TwoViewTriangulation triangulate_two_view(const Rigid3d& cam2_from_cam1,
                                          const BearingCorrespondence& c, const FaceViews& faces,
                                          TriangulationMethod method) {
  const Eigen::Vector3d b1 = c.view1.bearing.normalized();
  const Eigen::Vector3d b2 = c.view2.bearing.normalized();
  TwoViewTriangulation result;
  result.point = method == TriangulationMethod::kLinear ? linear_point(cam2_from_cam1, b1, b2)
                                                        : midpoint(cam2_from_cam1, b1, b2);
  const Eigen::Vector3d in_cam2 = cam2_from_cam1 * result.point;
  result.depth1 = result.point.dot(b1);
  result.depth2 = in_cam2.dot(b2);
  const Eigen::Vector3d center2 = cam2_from_cam1.inverse().translation;
  result.parallax = angle_between(result.point, result.point - center2);
  result.reprojection_error1_px = face_reprojection_error(result.point, c.view1, faces);
  result.reprojection_error2_px = face_reprojection_error(in_cam2, c.view2, faces);
  return result;
}

std::optional<Eigen::Vector3d> triangulate_multiview(const std::vector<PointObservation>& views) {
  if (views.size() < 2) return std::nullopt;
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const PointObservation& view : views) {
    const Eigen::Vector3d b = view.bearing.normalized();
    const Eigen::Matrix3d r = view.cam_from_world.rotation_matrix();
    const Eigen::Matrix3d q = r.transpose() * (Eigen::Matrix3d::Identity() - b * b.transpose());
    a += q * r;
    rhs -= q * view.cam_from_world.translation;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(a);
  if (eigen.eigenvalues()(0) < kMinMultiviewEigenvalue * views.size()) return std::nullopt;
  const Eigen::Vector3d point = a.ldlt().solve(rhs);
  for (const PointObservation& view : views) {
    if ((view.cam_from_world * point).dot(view.bearing) <= 0.0) return std::nullopt;
  }
  return point;
}

}  // namespace cubemap
