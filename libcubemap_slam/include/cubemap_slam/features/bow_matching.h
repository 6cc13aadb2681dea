#pragma once

#include <cstddef>
#include <utility>
#include <vector>

#include "cubemap_slam/features/orb_extractor.h"
#include "cubemap_slam/place/bow_vector.h"

namespace cubemap_slam {

struct BowMatchOptions {
  int max_descriptor_distance = 50;  ///< ORB-SLAM's TH_LOW
  double ratio = 0.75;               ///< best / second best (ORB-SLAM's SearchByBoW: 0.75)
  bool check_orientation = true;     ///< rotation consistency per pair of faces
};

/// Descriptor matching accelerated by the direct index (ORB-SLAM's SearchByBoW): a feature
/// of `a` is compared only with the features of `b` under the same vocabulary node. Only
/// features with `use_a[i]` / `use_b[j]` set take part (empty: all). Each feature of b
/// takes at most one of a (the nearest). Returns (index in a, index in b) pairs.
std::vector<std::pair<size_t, size_t>> match_by_words(
    const FrameFeatures& a, const FeatureVector& words_a, const std::vector<char>& use_a,
    const FrameFeatures& b, const FeatureVector& words_b, const std::vector<char>& use_b,
    const BowMatchOptions& options = {});

}  // namespace cubemap_slam
