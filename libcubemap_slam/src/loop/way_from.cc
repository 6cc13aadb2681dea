#include "cubemap_slam/loop/way_from.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <queue>
#include <utility>

namespace cubemap_slam {

WayFrom::WayFrom(const std::vector<KeyframeNode>& nodes, KeyFrameId origin) : origin_(origin) {
  std::vector<const KeyframeNode*> by_id;
  for (const KeyframeNode& n : nodes) by_id.push_back(&n);
  std::sort(by_id.begin(), by_id.end(),
            [](const KeyframeNode* a, const KeyframeNode* b) { return a->id < b->id; });
  stops_.resize(by_id.size());
  for (size_t i = 0; i < by_id.size(); ++i) {
    index_[by_id[i]->id] = i;
    stops_[i].centre = by_id[i]->cam_from_world.inverse().translation;
    stops_[i].way = std::numeric_limits<double>::infinity();
  }
  // (neighbour, across a loop edge) per keyframe.
  std::vector<std::vector<std::pair<size_t, bool>>> adjacent(by_id.size());
  const auto link = [&](size_t a, KeyFrameId other, bool loop) {
    const auto b = index_.find(other);
    if (b == index_.end()) return;
    adjacent[a].emplace_back(b->second, loop);
    adjacent[b->second].emplace_back(a, loop);
  };
  std::vector<double> steps;
  for (size_t i = 0; i < by_id.size(); ++i) {
    const std::optional<KeyFrameId>& relocalized = by_id[i]->relocalized_against;
    if (relocalized && index_.count(*relocalized)) {
      // Placed from the keyframe relocalized against: the way goes on from there.
      link(i, *relocalized, false);
    } else if (i > 0) {
      link(i, by_id[i - 1]->id, false);
      steps.push_back((stops_[i].centre - stops_[i - 1].centre).norm());
    }
    for (KeyFrameId other : by_id[i]->loop_edges) link(i, other, true);
  }
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
    median_step_ = steps[steps.size() / 2];
  }
  const auto start = index_.find(origin);
  if (start == index_.end()) return;
  // Dijkstra.
  using Entry = std::pair<double, size_t>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  stops_[start->second].way = 0.0;
  queue.emplace(0.0, start->second);
  while (!queue.empty()) {
    const auto [d, i] = queue.top();
    queue.pop();
    if (d > stops_[i].way) continue;
    for (const auto& [j, loop] : adjacent[i]) {
      const double via = d + (stops_[j].centre - stops_[i].centre).norm();
      if (via < stops_[j].way) {
        stops_[j].way = via;
        stops_[j].across_loop = stops_[i].across_loop || loop;
        queue.emplace(via, j);
      }
    }
  }
}

double WayFrom::to(KeyFrameId other) const {
  const auto i = index_.find(other);
  return i != index_.end() ? stops_[i->second].way : std::numeric_limits<double>::infinity();
}

bool WayFrom::joins_a_revisit(KeyFrameId other, double ratio) const {
  const auto i = index_.find(other), o = index_.find(origin_);
  if (i == index_.end() || o == index_.end() || other == origin_) return false;
  const Stop& stop = stops_[i->second];
  if (!std::isfinite(stop.way) || stop.across_loop) return false;
  const double straight = std::max((stop.centre - stops_[o->second].centre).norm(), median_step_);
  return straight > 0.0 && stop.way >= ratio * straight;
}

}  // namespace cubemap_slam
