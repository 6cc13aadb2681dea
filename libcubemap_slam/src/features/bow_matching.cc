#include "cubemap_slam/features/bow_matching.h"

#include <algorithm>
#include <map>

#include "cubemap_slam/features/best_match.h"

namespace cubemap_slam {

std::vector<std::pair<size_t, size_t>> match_by_words(
    const FrameFeatures& a, const FeatureVector& words_a, const std::vector<char>& use_a,
    const FrameFeatures& b, const FeatureVector& words_b, const std::vector<char>& use_b,
    const BowMatchOptions& options) {
  const auto usable = [](const std::vector<char>& use, size_t i) {
    return use.empty() || (i < use.size() && use[i]);
  };
  std::vector<int> best_for_b(b.size(), BestMatch::kNone);
  std::vector<long> match_of_b(b.size(), -1);
  for_each_shared_node(words_a, words_b,
                       [&](const std::vector<uint32_t>& in_a, const std::vector<uint32_t>& in_b) {
                         for (uint32_t i : in_a) {
                           if (i >= a.size() || !usable(use_a, i)) continue;
                           BestMatch m;
                           for (uint32_t j : in_b)
                             if (j < b.size() && usable(use_b, j))
                               m.offer(hamming_distance(a.descriptor(i), b.descriptor(j)), j);
                           if (!m.accepted(options.max_descriptor_distance, options.ratio, true))
                             continue;
                           if (m.best >= best_for_b[m.index]) continue;
                           best_for_b[m.index] = m.best;
                           match_of_b[m.index] = static_cast<long>(i);
                         }
                       });
  // Rotation consistency within each pair of faces (the in-plane rotation between two
  // views differs from one pair of faces to another).
  std::map<std::pair<int, int>, std::vector<size_t>> by_faces;
  for (size_t j = 0; j < b.size(); ++j)
    if (match_of_b[j] >= 0)
      by_faces[{a.keypoints()[match_of_b[j]].face, b.keypoints()[j].face}].push_back(j);
  std::vector<std::pair<size_t, size_t>> matches;
  for (const auto& [faces, js] : by_faces) {
    std::vector<float> change;
    for (size_t j : js)
      change.push_back(b.keypoints()[j].angle - a.keypoints()[match_of_b[j]].angle);
    const std::vector<char> keep =
        options.check_orientation ? rotation_consistent(change) : std::vector<char>(js.size(), 1);
    for (size_t n = 0; n < js.size(); ++n)
      if (keep[n]) matches.emplace_back(static_cast<size_t>(match_of_b[js[n]]), js[n]);
  }
  std::sort(matches.begin(), matches.end());
  return matches;
}

}  // namespace cubemap_slam
