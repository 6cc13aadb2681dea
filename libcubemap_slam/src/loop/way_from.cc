#include "cubemap_slam/loop/way_from.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <utility>

namespace cubemap_slam {

WayFrom::WayFrom(const std::vector<KeyframeNode>& nodes, KeyFrameId origin) : origin_(origin) {
  std::vector<const KeyframeNode*> by_id;
  for (const KeyframeNode& n : nodes) by_id.push_back(&n);
  std::sort(by_id.begin(), by_id.end(),
            [](const KeyframeNode* a, const KeyframeNode* b) { return a->id < b->id; });
  std::unordered_map<KeyFrameId, size_t> index;
  std::vector<Eigen::Vector3d> centres(by_id.size());
  for (size_t i = 0; i < by_id.size(); ++i) {
    index[by_id[i]->id] = i;
    centres[i] = by_id[i]->cam_from_world.inverse().translation;
    centre_[by_id[i]->id] = centres[i];
  }
  // (neighbour, across a loop edge) per keyframe.
  std::vector<std::vector<std::pair<size_t, bool>>> adjacent(by_id.size());
  const auto link = [&](size_t a, KeyFrameId other, bool loop) {
    const auto b = index.find(other);
    if (b == index.end()) return;
    adjacent[a].emplace_back(b->second, loop);
    adjacent[b->second].emplace_back(a, loop);
  };
  std::vector<double> steps;
  for (size_t i = 0; i < by_id.size(); ++i) {
    if (i > 0) {
      link(i, by_id[i - 1]->id, false);
      steps.push_back((centres[i] - centres[i - 1]).norm());
    }
    for (KeyFrameId other : by_id[i]->loop_edges) link(i, other, true);
  }
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
    median_step_ = steps[steps.size() / 2];
  }
  const auto start = index.find(origin);
  if (start == index.end()) return;
  // Dijkstra.
  std::vector<double> distance(by_id.size(), std::numeric_limits<double>::infinity());
  std::vector<char> across(by_id.size(), 0);
  using Entry = std::pair<double, size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  distance[start->second] = 0.0;
  queue.emplace(0.0, start->second);
  while (!queue.empty()) {
    const auto [d, i] = queue.top();
    queue.pop();
    if (d > distance[i]) continue;
    for (const auto& [j, loop] : adjacent[i]) {
      const double via = d + (centres[j] - centres[i]).norm();
      if (via < distance[j]) {
        distance[j] = via;
        across[j] = across[i] || loop;
        queue.emplace(via, j);
      }
    }
  }
  for (size_t i = 0; i < by_id.size(); ++i) {
    way_[by_id[i]->id] = distance[i];
    if (across[i]) across_loop_.insert(by_id[i]->id);
  }
}

double WayFrom::to(KeyFrameId other) const {
  const auto w = way_.find(other);
  return w != way_.end() ? w->second : std::numeric_limits<double>::infinity();
}

bool WayFrom::joins_a_revisit(KeyFrameId other, double ratio) const {
  const auto w = way_.find(other);
  if (w == way_.end() || other == origin_ || !std::isfinite(w->second) ||
      across_loop_.count(other)) {
    return false;
  }
  const double straight = std::max((centre_.at(other) - centre_.at(origin_)).norm(), median_step_);
  return straight > 0.0 && w->second >= ratio * straight;
}

}  // namespace cubemap_slam
