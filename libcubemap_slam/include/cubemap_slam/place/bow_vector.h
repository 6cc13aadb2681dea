#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace cubemap_slam {

/// A 256-bit ORB descriptor.
using OrbDescriptor = std::array<uint8_t, 32>;

/// Index of a leaf (a word) of a vocabulary, and of any node of its tree.
using WordId = uint32_t;
using NodeId = uint32_t;

/// A bag of words: (word, weight) pairs sorted by word, weights L1-normalised (sum of
/// |weight| = 1) once built by Vocabulary::transform.
struct BowVector {
  std::vector<std::pair<WordId, double>> entries;
  bool empty() const { return entries.empty(); }
  std::size_t size() const { return entries.size(); }
};

/// The direct index: per vocabulary node at the chosen depth (ascending node ids), the
/// indices of the features that fell under it. Matching compares only features under the
/// same node (ORB-SLAM's SearchByBoW).
struct FeatureVector {
  std::vector<std::pair<NodeId, std::vector<uint32_t>>> nodes;
  bool empty() const { return nodes.empty(); }
};

/// DBoW2's L1 score of two L1-normalised bags: 1 - |a - b|_1 / 2, in [0, 1] (1: the same
/// words in the same proportions).
double l1_score(const BowVector& a, const BowVector& b);

/// Number of words the two bags share.
std::size_t shared_words(const BowVector& a, const BowVector& b);

}  // namespace cubemap_slam
