#pragma once
// Hand-built views for unit tests of the SLAM's units: world points with random ORB
// descriptors, and the features a camera sees of them (exact projections onto the rig's faces,
// level 0), so that what matching, mapping and loop closing should find is known.
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/features/orb_extractor.h"
#include "cubemap_slam/rig.h"

namespace cubemap_slam::test {

using Descriptor = std::array<uint8_t, 32>;

struct World {
  std::vector<Eigen::Vector3d> points;
  std::vector<Descriptor> descriptors;
};

Descriptor random_descriptor(std::mt19937& rng);

/// `n` points in a shell 3 to 6 m around the origin (every face sees some), each with its own
/// random descriptor.
World random_shell_world(size_t n, unsigned seed);

/// The features a camera at cam_from_world sees of `world` within `max_distance` (exact
/// pixels, level 0), and which world point each keypoint is.
std::shared_ptr<const FrameFeatures> observe(
    const Rig& rig, const World& world, const cubemap::Rigid3d& cam_from_world,
    std::vector<size_t>* point_of_keypoint,
    double max_distance = std::numeric_limits<double>::infinity());

/// A camera at `centre` turned by `yaw` about the world's y axis (y down: yaw 0 looks along
/// +z), as cam_from_world.
cubemap::Rigid3d camera_at(const Eigen::Vector3d& centre, double yaw);

}  // namespace cubemap_slam::test
