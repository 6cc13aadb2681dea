#include "cubemap_slam/io/tum_trajectory.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "cubemap/file_format_error.h"
#include "cubemap_slam/io/atomic_file.h"
#include "cubemap_slam/io/text_records.h"

namespace cubemap_slam {

Trajectory read_tum_trajectory(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw cubemap::FileFormatError(path, 0, "cannot open the trajectory file");
  return parse_tum_trajectory(in, path);
}

Trajectory parse_tum_trajectory(std::istream& in, const std::string& path) {
  Trajectory trajectory;
  for_each_record(in, [&](int number, std::istringstream& fields) {
    double v[8];
    for (double& x : v) {
      std::string token;
      if (!(fields >> token)) {
        throw cubemap::FileFormatError(path, number, "expected 8 numbers 't tx ty tz qx qy qz qw'");
      }
      if (!parse_number(token, &x)) {
        throw cubemap::FileFormatError(path, number, "'" + token + "' is not a number");
      }
    }
    std::string extra;
    if (fields >> extra) {
      throw cubemap::FileFormatError(path, number, "more than 8 values on the line");
    }
    const Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
    if (q.norm() < 1e-6) throw cubemap::FileFormatError(path, number, "zero quaternion");
    if (!trajectory.empty() && !(v[0] > trajectory.back().timestamp)) {
      throw cubemap::FileFormatError(path, number, "timestamps must increase");
    }
    trajectory.push_back({v[0], cubemap::Rigid3d(q, Eigen::Vector3d(v[1], v[2], v[3]))});
  });
  if (trajectory.empty()) throw cubemap::FileFormatError(path, 0, "no poses in the file");
  return trajectory;
}

std::string format_tum_line(const StampedPose& pose) {
  const Eigen::Vector3d& t = pose.world_from_cam.translation;
  const Eigen::Quaterniond q = pose.world_from_cam.rotation.normalized();
  char text[256];
  std::snprintf(text, sizeof(text), "%.9f %.9f %.9f %.9f %.9f %.9f %.9f %.9f", pose.timestamp,
                t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w());
  return text;
}

void write_tum_trajectory(const std::string& path, const Trajectory& trajectory) {
  std::string text = "# timestamp tx ty tz qx qy qz qw (camera pose in the world, T_wc)\n";
  for (const StampedPose& pose : trajectory) text += format_tum_line(pose) + "\n";
  write_file_atomically(path, text);
}

}  // namespace cubemap_slam
