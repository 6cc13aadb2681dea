#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <vector>

#include "cubemap_slam/place/bow_vector.h"

namespace cubemap_slam {

inline constexpr WordId kNoWord = std::numeric_limits<WordId>::max();

/// One node of a vocabulary tree. Node 0 is the root; a node's parent always has a smaller
/// id. Leaves are the words, with their IDF weight.
struct VocabularyNode {
  NodeId parent = 0;
  std::vector<NodeId> children;
  OrbDescriptor descriptor{};
  double weight = 0.0;  ///< the word's IDF weight (leaves only)
  int depth = 0;        ///< 0 at the root
  WordId word = kNoWord;
};

struct VocabularyTrainingOptions {
  int branching = 10;       ///< k: children per node
  int levels = 5;           ///< L: depth of the leaves below the root
  uint64_t seed = 1;        ///< the same seed and data give the same tree, bit for bit
  int max_iterations = 10;  ///< k-medians rounds per node
  void validate() const;
};

/// A hierarchical k-medians tree of ORB descriptors (DBoW2's vocabulary): k-means++ seeding,
/// bitwise-majority centres, TF-IDF word weights, L1 scores. Immutable once built; safe to
/// share between threads.
class Vocabulary {
 public:
  Vocabulary() = default;
  /// A tree from its nodes (node 0 the root, parents before children). Throws
  /// std::invalid_argument when the nodes do not form such a tree.
  Vocabulary(int branching, int levels, std::vector<VocabularyNode> nodes);

  /// Trains from the descriptors of a set of images (one list per image: the IDF weights
  /// count images). `progress`, when given, is called with (nodes clustered, nodes queued).
  static Vocabulary train(const std::vector<std::vector<OrbDescriptor>>& images,
                          const VocabularyTrainingOptions& options = {},
                          const std::function<void(size_t, size_t)>& progress = {});

  bool empty() const { return words_.empty(); }
  int branching() const { return branching_; }
  int levels() const { return levels_; }
  size_t num_words() const { return words_.size(); }
  const std::vector<VocabularyNode>& nodes() const { return nodes_; }
  /// The node of each word.
  NodeId word_node(WordId word) const { return words_[word]; }
  /// FNV-1a hash of the tree (structure, descriptors, weights): names a vocabulary in files
  /// that depend on it.
  uint64_t checksum() const { return checksum_; }

  /// The word of one descriptor (descending by nearest child); with `node_at_depth`, also
  /// the node on its path at depth `depth` (or the word's node when the leaf is shallower).
  WordId word_of(const uint8_t* descriptor, int depth = 0, NodeId* node_at_depth = nullptr) const;

  /// The bag of words of `count` descriptors (32 bytes each, rows `stride` bytes apart),
  /// TF-IDF weighted and L1-normalised, and, when `features` is given, the direct index at
  /// `direct_index_depth` below the root (ORB-SLAM: 4 levels up from 6-level leaves, i.e. 2).
  void transform(const uint8_t* descriptors, size_t count, size_t stride, BowVector* bow,
                 FeatureVector* features = nullptr, int direct_index_depth = 2) const;

  /// L1 score (bow_vector.h).
  static double score(const BowVector& a, const BowVector& b) { return l1_score(a, b); }

 private:
  int branching_ = 0;
  int levels_ = 0;
  std::vector<VocabularyNode> nodes_;
  std::vector<NodeId> words_;
  uint64_t checksum_ = 0;
};

}  // namespace cubemap_slam
