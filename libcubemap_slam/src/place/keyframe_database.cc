#include "cubemap_slam/place/keyframe_database.h"

#include <algorithm>
#include <limits>
#include <map>
#include <set>

namespace cubemap_slam {

int direct_index_depth(const Vocabulary& vocabulary) {
  return std::max(1, std::min(2, vocabulary.levels() - 1));
}

KeyframeWords words_of(const Vocabulary& vocabulary, const FrameFeatures& features, KeyFrameId id) {
  KeyframeWords words;
  words.id = id;
  if (features.size() == 0) return words;
  const cv::Mat& d = features.descriptors();
  vocabulary.transform(d.ptr<uint8_t>(0), features.size(), d.step[0], &words.bow, &words.features,
                       direct_index_depth(vocabulary));
  return words;
}

void KeyframeDatabase::add_keyframe(KeyFrameId kf, const FrameFeatures& features) {
  add(words_of(vocabulary_, features, kf));
}

KeyframeDatabase::KeyframeDatabase(const Vocabulary& vocabulary)
    : vocabulary_(vocabulary), inverted_(vocabulary.num_words()) {}

void KeyframeDatabase::unlink_locked(const KeyframeWords& entry) {
  for (const auto& [w, weight] : entry.bow.entries) {
    if (w >= inverted_.size()) continue;
    auto& list = inverted_[w];
    list.erase(std::remove(list.begin(), list.end(), entry.id), list.end());
  }
}

void KeyframeDatabase::add(KeyframeWords words) {
  const KeyFrameId id = words.id;
  auto entry = std::make_shared<const KeyframeWords>(std::move(words));
  const std::lock_guard<std::mutex> lock(mutex_);
  if (const auto old = entries_.find(id); old != entries_.end()) unlink_locked(*old->second);
  unindexed_.erase(id);
  for (const auto& [w, weight] : entry->bow.entries)
    if (w < inverted_.size()) inverted_[w].push_back(id);
  entries_[id] = std::move(entry);
}

void KeyframeDatabase::add_unindexed(KeyframeWords words) {
  const KeyFrameId id = words.id;
  auto entry = std::make_shared<const KeyframeWords>(std::move(words));
  const std::lock_guard<std::mutex> lock(mutex_);
  if (const auto old = entries_.find(id); old != entries_.end()) {
    unlink_locked(*old->second);
    entries_.erase(old);
  }
  unindexed_[id] = std::move(entry);
}

void KeyframeDatabase::erase(KeyFrameId kf) {
  const std::lock_guard<std::mutex> lock(mutex_);
  unindexed_.erase(kf);
  const auto it = entries_.find(kf);
  if (it == entries_.end()) return;
  unlink_locked(*it->second);
  entries_.erase(it);
}

void KeyframeDatabase::clear() {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (auto& list : inverted_) list.clear();
  entries_.clear();
  unindexed_.clear();
}

size_t KeyframeDatabase::size() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return entries_.size();
}

std::shared_ptr<const KeyframeWords> KeyframeDatabase::words(KeyFrameId kf) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (const auto it = entries_.find(kf); it != entries_.end()) return it->second;
  const auto it = unindexed_.find(kf);
  return it == unindexed_.end() ? nullptr : it->second;
}

std::vector<PlaceCandidate> KeyframeDatabase::relocalization_candidates(
    const BowVector& query, const Map& map, const RelocalizationQueryOptions& options) const {
  return candidates(query, {}, std::numeric_limits<KeyFrameId>::max(), 0.0, map, options);
}

std::vector<PlaceCandidate> KeyframeDatabase::loop_candidates(
    KeyFrameId kf, const std::set<KeyFrameId>& excluded, double min_score, const Map& map,
    const RelocalizationQueryOptions& options) const {
  const auto entry = words(kf);
  if (!entry) return {};
  return candidates(entry->bow, excluded, kf, min_score, map, options);
}

std::vector<PlaceCandidate> KeyframeDatabase::candidates(
    const BowVector& query, const std::set<KeyFrameId>& excluded, KeyFrameId below,
    double min_score, const Map& map, const RelocalizationQueryOptions& options) const {
  // 1. Shared words per keyframe, and the entries of those that share enough.
  std::map<KeyFrameId, PlaceCandidate> scored;
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::unordered_map<KeyFrameId, size_t> shared;
    for (const auto& [w, weight] : query.entries)
      if (w < inverted_.size())
        for (KeyFrameId kf : inverted_[w])
          if (kf < below && !excluded.count(kf)) ++shared[kf];
    size_t most = 0;
    for (const auto& [kf, n] : shared) most = std::max(most, n);
    const double min_shared = options.min_shared_ratio * static_cast<double>(most);
    for (const auto& [kf, n] : shared) {
      if (static_cast<double>(n) < min_shared || n == 0) continue;
      PlaceCandidate c;
      c.keyframe = kf;
      c.shared_words = n;
      c.score = vocabulary_.score(query, entries_.at(kf)->bow);
      if (c.score < min_score) continue;
      scored[kf] = c;
    }
  }
  if (scored.empty()) return {};
  // 2. Scores summed over covisible groups (the map's lock only, outside ours).
  std::vector<PlaceCandidate> leaders;
  double best_group = 0.0;
  for (const auto& [kf, c] : scored) {
    if (!map.has_keyframe(kf)) continue;
    PlaceCandidate leader = c;
    double sum = c.score;
    for (KeyFrameId n : map.best_covisible(kf, options.group_size)) {
      const auto it = scored.find(n);
      if (it == scored.end()) continue;
      sum += it->second.score;
      if (it->second.score > leader.score) leader = it->second;
    }
    leader.group_score = sum;
    best_group = std::max(best_group, sum);
    leaders.push_back(leader);
  }
  // 3. The best keyframe of each group above the threshold, once each, best group first.
  std::sort(leaders.begin(), leaders.end(), [](const PlaceCandidate& a, const PlaceCandidate& b) {
    return a.group_score != b.group_score ? a.group_score > b.group_score : a.keyframe < b.keyframe;
  });
  std::vector<PlaceCandidate> result;
  std::set<KeyFrameId> taken;
  for (const PlaceCandidate& c : leaders) {
    if (c.group_score < options.min_group_ratio * best_group) break;
    if (!taken.insert(c.keyframe).second) continue;
    result.push_back(c);
    if (result.size() >= options.max_candidates) break;
  }
  return result;
}

}  // namespace cubemap_slam
