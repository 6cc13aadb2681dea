#include "test_support/board_pose.h"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/SVD>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace cubemap_test {
namespace {

struct ReprojectionCost {
  ReprojectionCost(const cubemap::OcamModel& camera, const BoardCorner& corner)
      : camera(camera), corner(corner) {}

  template <typename T>
  bool operator()(const T* angle_axis, const T* translation, T* residual) const {
    const Eigen::Matrix<T, 3, 1> p = corner.board_point.cast<T>();
    Eigen::Matrix<T, 3, 1> rotated;
    ceres::AngleAxisRotatePoint(angle_axis, p.data(), rotated.data());
    const Eigen::Matrix<T, 3, 1> in_cam =
        rotated + Eigen::Map<const Eigen::Matrix<T, 3, 1>>(translation);
    const Eigen::Matrix<T, 2, 1> pixel = camera.project_unchecked(in_cam);
    residual[0] = pixel.x() - T(corner.pixel.x());
    residual[1] = pixel.y() - T(corner.pixel.y());
    return true;
  }

  const cubemap::OcamModel& camera;
  BoardCorner corner;
};

}  // namespace

std::vector<std::vector<BoardCorner>> read_ladybug_corners(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::vector<std::vector<BoardCorner>> images(10);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line.rfind("image_index", 0) == 0) continue;
    std::stringstream fields(line);
    std::string cell;
    std::vector<double> v;
    while (std::getline(fields, cell, ',')) v.push_back(std::stod(cell));
    if (v.size() != 7) throw std::runtime_error(path + ": bad row '" + line + "'");
    const int image = static_cast<int>(v[0]);
    if (image < 1 || image > 9) throw std::runtime_error(path + ": bad image index");
    images[image].push_back(
        BoardCorner{Eigen::Vector2d(v[2] - 1.0, v[3] - 1.0), Eigen::Vector3d(v[4], v[5], v[6])});
  }
  return images;
}

BoardPose fit_board_pose(const cubemap::OcamModel& camera,
                         const std::vector<BoardCorner>& corners) {
  // Homography on bearings: b ~ [r1 r2 t] (X, Y, 1). Each corner gives two rows of b x (H p) = 0.
  Eigen::MatrixXd a(2 * corners.size(), 9);
  for (size_t i = 0; i < corners.size(); ++i) {
    const Eigen::Vector3d b = camera.unproject(corners[i].pixel);
    const Eigen::Vector3d p(corners[i].board_point.x(), corners[i].board_point.y(), 1.0);
    a.row(2 * i) << Eigen::RowVector3d::Zero(), -b.z() * p.transpose(), b.y() * p.transpose();
    a.row(2 * i + 1) << b.z() * p.transpose(), Eigen::RowVector3d::Zero(), -b.x() * p.transpose();
  }
  const Eigen::VectorXd h =
      Eigen::JacobiSVD<Eigen::MatrixXd>(a, Eigen::ComputeFullV).matrixV().col(8);
  Eigen::Matrix3d hm;
  hm << h(0), h(1), h(2), h(3), h(4), h(5), h(6), h(7), h(8);
  // Positive depth along the bearings.
  const Eigen::Vector3d p0(corners[0].board_point.x(), corners[0].board_point.y(), 1.0);
  if ((hm * p0).dot(camera.unproject(corners[0].pixel)) < 0.0) hm = -hm;
  const double scale = 2.0 / (hm.col(0).norm() + hm.col(1).norm());
  Eigen::Matrix3d r;
  r.col(0) = hm.col(0) * scale;
  r.col(1) = hm.col(1) * scale;
  r.col(2) = r.col(0).cross(r.col(1));
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  r = svd.matrixU() * svd.matrixV().transpose();
  Eigen::Vector3d t = hm.col(2) * scale;

  double angle_axis[3];
  ceres::RotationMatrixToAngleAxis(
      ceres::ColumnMajorAdapter3x3(static_cast<const double*>(r.data())), angle_axis);
  ceres::Problem problem;
  for (const BoardCorner& corner : corners) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ReprojectionCost, 2, 3, 3>(
                                 new ReprojectionCost(camera, corner)),
                             nullptr, angle_axis, t.data());
  }
  ceres::Solver::Options options;
  options.max_num_iterations = 100;
  options.function_tolerance = 1e-14;
  options.parameter_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  BoardPose pose;
  Eigen::Matrix3d fitted;
  ceres::AngleAxisToRotationMatrix(angle_axis, ceres::ColumnMajorAdapter3x3(fitted.data()));
  pose.rotation = Eigen::Quaterniond(fitted);
  pose.translation = t;
  double sum = 0.0;
  for (const BoardCorner& corner : corners) {
    sum +=
        (camera.project_unchecked(pose.to_camera(corner.board_point)) - corner.pixel).squaredNorm();
  }
  pose.rms_px = std::sqrt(sum / corners.size());
  return pose;
}

}  // namespace cubemap_test
