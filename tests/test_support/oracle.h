#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace cubemap_test {

/// One row of an oracle CSV from the OCamCalib toolbox's C functions, in the toolbox's
/// frames: pixel (row, col), ray (X, Y, Z) with X along rows and Z backwards.
struct OracleRow {
  std::string kind;  ///< "cam2world" or "world2cam"
  double row = 0, col = 0;
  Eigen::Vector3d ray = Eigen::Vector3d::Zero();
  double row_back = 0, col_back = 0;
};

struct Oracle {
  std::vector<OracleRow> rows;
  /// The toolbox example world2cam(100, 200, -300) from the header.
  double example_row = 0, example_col = 0;
};

/// Reads ../shared/data/oracle/<name>.csv. Throws std::runtime_error when unreadable.
Oracle read_oracle(const std::string& path);

/// Toolbox ray (X along rows, Y along columns, Z backwards) in the project's camera frame.
inline Eigen::Vector3d toolbox_to_camera(const Eigen::Vector3d& ray) {
  return Eigen::Vector3d(ray.y(), ray.x(), -ray.z());
}

}  // namespace cubemap_test
