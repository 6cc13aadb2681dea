#pragma once

#include <istream>
#include <string>
#include <vector>

#include "cubemap/rigid3.h"

namespace cubemap_slam {

/// A camera pose at a time: the camera's pose in the world (T_wc), as TUM files store it.
struct StampedPose {
  double timestamp = 0.0;  ///< seconds
  cubemap::Rigid3d world_from_cam;
};

using Trajectory = std::vector<StampedPose>;

/// Reads a TUM trajectory ("t tx ty tz qx qy qz qw" per line, '#' comments). Throws
/// cubemap::FileFormatError "<file>:<line>: <problem>" for a missing file, a malformed line,
/// a zero quaternion, non-increasing timestamps, or no poses at all.
Trajectory read_tum_trajectory(const std::string& path);
/// The same from a stream; `name` is the file errors name.
Trajectory parse_tum_trajectory(std::istream& in, const std::string& name);

/// One TUM line (no newline), full precision.
std::string format_tum_line(const StampedPose& pose);

/// Writes a TUM trajectory so that `path` is either the old file or the complete new one.
/// Throws std::runtime_error when it cannot write.
void write_tum_trajectory(const std::string& path, const Trajectory& trajectory);

}  // namespace cubemap_slam
