#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace cubemap_slam {

/// A corner candidate: pixel and detector response.
struct Corner {
  int x = 0;
  int y = 0;
  float response = 0.0f;
};

/// Picks at most `count` of `corners` spread over `area` the way ORB-SLAM's extractor does
/// (Mur-Artal et al. 2015): the area is split into quarters, the quarter holding the most
/// candidates first, until there are `count` non-empty cells or no cell holds more than one;
/// the strongest candidate of each cell is kept. Returns indices into `corners`, ascending.
/// Candidates outside `area` are ignored.
std::vector<int> quadtree_spread(const std::vector<Corner>& corners, const cv::Rect& area,
                                 int count);

}  // namespace cubemap_slam
