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

/// Calls f(value in a, value in b) for every key both lists hold (both sorted by key): the
/// merge walk of bags of words and direct indices.
template <typename K, typename A, typename B, typename F>
void for_each_shared_key(const std::vector<std::pair<K, A>>& a,
                         const std::vector<std::pair<K, B>>& b, F f) {
  auto i = a.begin();
  auto j = b.begin();
  while (i != a.end() && j != b.end()) {
    if (i->first < j->first) {
      ++i;
    } else if (j->first < i->first) {
      ++j;
    } else {
      f(i->second, j->second);
      ++i;
      ++j;
    }
  }
}

/// Calls f(features of a, features of b) for every node both direct indices hold.
template <typename F>
void for_each_shared_node(const FeatureVector& a, const FeatureVector& b, F f) {
  for_each_shared_key(a.nodes, b.nodes, f);
}

/// DBoW2's L1 score of two L1-normalised bags: 1 - |a - b|_1 / 2, in [0, 1] (1: the same
/// words in the same proportions).
double l1_score(const BowVector& a, const BowVector& b);

/// Number of words the two bags share.
std::size_t shared_words(const BowVector& a, const BowVector& b);

}  // namespace cubemap_slam
