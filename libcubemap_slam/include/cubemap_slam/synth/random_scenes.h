#pragma once

#include <random>

#include "cubemap_slam/synth/scene.h"

namespace cubemap_slam::synth {

/// A number drawn uniformly from [lo, hi).
inline double uniform(std::mt19937& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

/// A rectangular city block: the streets' centre lines form a rectangle of half extents
/// (half_x, half_y) about the origin; building fronts stand `setback` metres from them on
/// both sides, up to the cross streets' building lines. The block inside the streets
/// must be at least 8 m across (half extents above setback + 4).
struct CityBlockLayout {
  double half_x = 40.0, half_y = 25.0;
  double setback = 6.0;
  double parked_share = 0.3;  ///< share of kerb slots (6 m) taken by a parked box
};

/// The ground and the block's buildings into `scene` (whose textures must be set; the last
/// texture is the ground's): random widths (4 to 18 m), depths, heights (3 to 25 m) and
/// spacing, alleys (4 to 10 m gaps) and empty lots, parked car-sized boxes along the kerbs.
void add_city_block(Scene& scene, const CityBlockLayout& layout, std::mt19937& rng);

/// A room of half extents (half_x, half_y) and `height`, its floor at z = 0, and an elliptic
/// walk about its centre (semi-axes walk_x, walk_y) that furniture keeps clear of.
struct RoomLayout {
  double half_x = 4.0, half_y = 3.0, height = 3.0;
  double walk_x = 2.3, walk_y = 1.5;
};

/// Floor, ceiling and walls with random textures, one to four bright windows and a dark door
/// on the walls, three to nine pieces of furniture (boxes) by the walls and in the middle.
void add_random_room(Scene& scene, const RoomLayout& layout, std::mt19937& rng);

}  // namespace cubemap_slam::synth
