#include "cubemap_slam/place/vocabulary.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <map>
#include <random>
#include <stdexcept>
#include <string>

#include "cubemap_slam/features/orb_extractor.h"
#include "cubemap_slam/io/binary_io.h"

namespace cubemap_slam {
namespace {

int distance(const OrbDescriptor& a, const OrbDescriptor& b) {
  return hamming_distance(a.data(), b.data());
}

/// The bitwise majority of the descriptors (ties give 0): the k-medians centre under the
/// Hamming distance.
OrbDescriptor majority(const std::vector<const OrbDescriptor*>& members) {
  std::array<uint32_t, 256> ones{};
  for (const OrbDescriptor* d : members)
    for (int byte = 0; byte < 32; ++byte)
      for (int bit = 0; bit < 8; ++bit) ones[byte * 8 + bit] += ((*d)[byte] >> bit) & 1u;
  OrbDescriptor centre{};
  for (int b = 0; b < 256; ++b)
    if (2 * ones[b] > members.size()) centre[b / 8] |= static_cast<uint8_t>(1u << (b % 8));
  return centre;
}

/// k-means++ seeding: the first centre uniformly, each next with probability proportional
/// to the squared distance to the nearest centre chosen so far.
std::vector<OrbDescriptor> seed_centres(const std::vector<const OrbDescriptor*>& data, int k,
                                        std::mt19937_64& rng) {
  std::vector<OrbDescriptor> centres;
  std::uniform_int_distribution<size_t> first(0, data.size() - 1);
  centres.push_back(*data[first(rng)]);
  std::vector<double> nearest(data.size());
  for (size_t i = 0; i < data.size(); ++i) nearest[i] = distance(*data[i], centres[0]);
  while (static_cast<int>(centres.size()) < k) {
    double total = 0.0;
    for (double d : nearest) total += d * d;
    if (total <= 0.0) break;  // every descriptor equals a centre: fewer distinct clusters
    std::uniform_real_distribution<double> pick(0.0, total);
    double target = pick(rng);
    size_t chosen = data.size() - 1;
    for (size_t i = 0; i < data.size(); ++i) {
      target -= nearest[i] * nearest[i];
      if (target <= 0.0) {
        chosen = i;
        break;
      }
    }
    centres.push_back(*data[chosen]);
    for (size_t i = 0; i < data.size(); ++i)
      nearest[i] = std::min<double>(nearest[i], distance(*data[i], centres.back()));
  }
  return centres;
}

/// k-medians of `data` into at most k non-empty clusters (centres and members).
std::vector<std::pair<OrbDescriptor, std::vector<const OrbDescriptor*>>> cluster(
    const std::vector<const OrbDescriptor*>& data, int k, int max_iterations,
    std::mt19937_64& rng) {
  std::vector<std::pair<OrbDescriptor, std::vector<const OrbDescriptor*>>> clusters;
  if (static_cast<int>(data.size()) <= k) {
    // DBoW2's rule: with no more descriptors than branches, each is a cluster of its own.
    for (const OrbDescriptor* d : data) clusters.push_back({*d, {d}});
    return clusters;
  }
  std::vector<OrbDescriptor> centres = seed_centres(data, k, rng);
  std::vector<int> assignment(data.size(), -1);
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    bool changed = false;
    for (size_t i = 0; i < data.size(); ++i) {
      int best = 0, best_distance = std::numeric_limits<int>::max();
      for (size_t c = 0; c < centres.size(); ++c) {
        const int d = distance(*data[i], centres[c]);
        if (d < best_distance) {
          best_distance = d;
          best = static_cast<int>(c);
        }
      }
      if (assignment[i] != best) {
        assignment[i] = best;
        changed = true;
      }
    }
    if (!changed && iteration > 0) break;
    std::vector<std::vector<const OrbDescriptor*>> members(centres.size());
    for (size_t i = 0; i < data.size(); ++i) members[assignment[i]].push_back(data[i]);
    for (size_t c = 0; c < centres.size(); ++c)
      if (!members[c].empty()) centres[c] = majority(members[c]);
  }
  std::vector<std::vector<const OrbDescriptor*>> members(centres.size());
  for (size_t i = 0; i < data.size(); ++i) members[assignment[i]].push_back(data[i]);
  for (size_t c = 0; c < centres.size(); ++c)
    if (!members[c].empty()) clusters.push_back({centres[c], std::move(members[c])});
  return clusters;
}

}  // namespace

void VocabularyTrainingOptions::validate() const {
  if (branching < 2 || branching > 64)
    throw std::invalid_argument("vocabulary: branching factor k must lie in [2, 64]");
  if (levels < 1 || levels > 10)
    throw std::invalid_argument("vocabulary: levels L must lie in [1, 10]");
  if (max_iterations < 1)
    throw std::invalid_argument("vocabulary: max_iterations must be at least 1");
}

Vocabulary::Vocabulary(int branching, int levels, std::vector<VocabularyNode> nodes)
    : branching_(branching), levels_(levels), nodes_(std::move(nodes)) {
  if (nodes_.empty()) throw std::invalid_argument("vocabulary: no nodes");
  nodes_[0].depth = 0;
  nodes_[0].parent = 0;
  for (auto& n : nodes_) n.children.clear();
  for (NodeId id = 1; id < nodes_.size(); ++id) {
    VocabularyNode& n = nodes_[id];
    if (n.parent >= id) {
      throw std::invalid_argument("vocabulary: node " + std::to_string(id) + " has parent " +
                                  std::to_string(n.parent) + ", which does not come before it");
    }
    if (nodes_[n.parent].word != kNoWord) {
      throw std::invalid_argument("vocabulary: node " + std::to_string(id) +
                                  " has a leaf as its parent");
    }
    n.depth = nodes_[n.parent].depth + 1;
    nodes_[n.parent].children.push_back(id);
  }
  for (NodeId id = 0; id < nodes_.size(); ++id) {
    VocabularyNode& n = nodes_[id];
    if (n.word != kNoWord) {
      n.word = static_cast<WordId>(words_.size());
      words_.push_back(id);
    } else if (n.children.empty() && id != 0) {
      throw std::invalid_argument("vocabulary: node " + std::to_string(id) +
                                  " is neither a leaf nor has children");
    }
  }
  if (words_.empty()) throw std::invalid_argument("vocabulary: no words");
  uint64_t hash = kFnv1aStart;
  hash = fnv1a(&branching_, sizeof(branching_), hash);
  hash = fnv1a(&levels_, sizeof(levels_), hash);
  for (const VocabularyNode& n : nodes_) {
    hash = fnv1a(&n.parent, sizeof(n.parent), hash);
    const uint8_t leaf = n.word != kNoWord;
    hash = fnv1a(&leaf, 1, hash);
    hash = fnv1a(n.descriptor.data(), n.descriptor.size(), hash);
    hash = fnv1a(&n.weight, sizeof(n.weight), hash);
  }
  checksum_ = hash;
}

Vocabulary Vocabulary::train(const std::vector<std::vector<OrbDescriptor>>& images,
                             const VocabularyTrainingOptions& options,
                             const std::function<void(size_t, size_t)>& progress) {
  options.validate();
  std::vector<const OrbDescriptor*> all;
  for (const auto& image : images)
    for (const OrbDescriptor& d : image) all.push_back(&d);
  if (all.empty()) throw std::invalid_argument("vocabulary: no descriptors to train on");

  std::mt19937_64 rng(options.seed);
  std::vector<VocabularyNode> nodes(1);
  // Breadth first, so that node ids grow with depth and the order never depends on timing.
  struct Pending {
    NodeId node;
    std::vector<const OrbDescriptor*> data;
  };
  std::deque<Pending> queue;
  queue.push_back({0, std::move(all)});
  size_t done = 0;
  while (!queue.empty()) {
    Pending p = std::move(queue.front());
    queue.pop_front();
    const int child_depth = nodes[p.node].depth + 1;
    for (auto& [centre, members] :
         cluster(p.data, options.branching, options.max_iterations, rng)) {
      VocabularyNode child;
      child.parent = p.node;
      child.descriptor = centre;
      child.depth = child_depth;
      const NodeId id = static_cast<NodeId>(nodes.size());
      // A cluster of one descriptor cannot split further: it becomes a word early.
      const bool leaf = child_depth >= options.levels || members.size() <= 1;
      child.word = leaf ? 0 : kNoWord;  // numbered by the constructor
      nodes.push_back(child);
      if (!leaf) queue.push_back({id, std::move(members)});
    }
    ++done;
    if (progress) progress(done, queue.size());
  }
  Vocabulary vocabulary(options.branching, options.levels, std::move(nodes));

  // IDF: log(images / images containing the word); log(images) for words no image has
  // (possible only for centres that won no descriptor when their own level was assigned).
  std::vector<size_t> containing(vocabulary.num_words(), 0);
  std::vector<uint32_t> last_image(vocabulary.num_words(), std::numeric_limits<uint32_t>::max());
  for (uint32_t i = 0; i < images.size(); ++i) {
    for (const OrbDescriptor& d : images[i]) {
      const WordId w = vocabulary.word_of(d.data());
      if (last_image[w] != i) {
        last_image[w] = i;
        ++containing[w];
      }
    }
  }
  std::vector<VocabularyNode> weighted = vocabulary.nodes_;
  const double n = static_cast<double>(images.size());
  for (WordId w = 0; w < vocabulary.num_words(); ++w)
    weighted[vocabulary.words_[w]].weight =
        containing[w] > 0 ? std::log(n / containing[w]) : std::log(std::max(n, 1.0));
  return Vocabulary(options.branching, options.levels, std::move(weighted));
}

WordId Vocabulary::word_of(const uint8_t* descriptor, int depth, NodeId* node_at_depth) const {
  if (words_.empty()) throw std::logic_error("Vocabulary::word_of on an empty vocabulary");
  NodeId node = 0;
  if (node_at_depth) *node_at_depth = 0;
  while (nodes_[node].word == kNoWord) {
    const std::vector<NodeId>& children = nodes_[node].children;
    NodeId best = children[0];
    int best_distance = std::numeric_limits<int>::max();
    for (NodeId c : children) {
      const int d = hamming_distance(descriptor, nodes_[c].descriptor.data());
      if (d < best_distance) {
        best_distance = d;
        best = c;
      }
    }
    node = best;
    if (node_at_depth && nodes_[node].depth <= depth) *node_at_depth = node;
  }
  return nodes_[node].word;
}

void Vocabulary::transform(const uint8_t* descriptors, size_t count, size_t stride, BowVector* bow,
                           FeatureVector* features, int direct_index_depth) const {
  // (word, feature) and (node, feature) pairs, sorted: cheaper than maps for a few thousand.
  std::vector<std::pair<WordId, uint32_t>> words(count);
  std::vector<std::pair<NodeId, uint32_t>> nodes(features ? count : 0);
  for (size_t i = 0; i < count; ++i) {
    NodeId node = 0;
    words[i] = {word_of(descriptors + i * stride, direct_index_depth, &node),
                static_cast<uint32_t>(i)};
    if (features) nodes[i] = {node, static_cast<uint32_t>(i)};
  }
  if (bow) {
    std::sort(words.begin(), words.end());
    bow->entries.clear();
    double total = 0.0;
    for (const auto& [w, i] : words) {
      const double weight = nodes_[words_[w]].weight;
      if (!(weight > 0.0)) continue;
      if (bow->entries.empty() || bow->entries.back().first != w) bow->entries.push_back({w, 0.0});
      bow->entries.back().second += weight;
      total += weight;
    }
    if (total > 0.0)
      for (auto& e : bow->entries) e.second /= total;
  }
  if (features) {
    std::sort(nodes.begin(), nodes.end());
    features->nodes.clear();
    for (const auto& [node, i] : nodes) {
      if (features->nodes.empty() || features->nodes.back().first != node)
        features->nodes.push_back({node, {}});
      features->nodes.back().second.push_back(i);
    }
  }
}

}  // namespace cubemap_slam
