#include "cubemap_slam/features/quadtree_spread.h"

#include <algorithm>
#include <cmath>
#include <queue>

namespace cubemap_slam {
namespace {

struct Cell {
  int x0, y0, x1, y1;        // half-open pixel bounds
  std::vector<int> members;  // indices into the corners
  int order;                 // creation order: ties break towards older cells
};

struct MoreMembers {
  const std::vector<Cell>* cells;
  bool operator()(int a, int b) const {
    const Cell& ca = (*cells)[a];
    const Cell& cb = (*cells)[b];
    if (ca.members.size() != cb.members.size()) return ca.members.size() < cb.members.size();
    return ca.order > cb.order;
  }
};

}  // namespace

std::vector<int> quadtree_spread(const std::vector<Corner>& corners, const cv::Rect& area,
                                 int count) {
  std::vector<int> kept;
  if (count <= 0 || corners.empty() || area.area() <= 0) return kept;
  std::vector<Cell> cells;
  cells.reserve(4 * static_cast<size_t>(count) + 4);
  // Square roots: ORB-SLAM starts from cells about as wide as the area is high.
  const int roots = std::max(
      1, static_cast<int>(std::lround(static_cast<double>(area.width) / std::max(1, area.height))));
  for (int r = 0; r < roots; ++r) {
    Cell cell{area.x + area.width * r / roots,
              area.y,
              area.x + area.width * (r + 1) / roots,
              area.y + area.height,
              {},
              static_cast<int>(cells.size())};
    cells.push_back(std::move(cell));
  }
  for (int i = 0; i < static_cast<int>(corners.size()); ++i) {
    const Corner& c = corners[i];
    if (!area.contains(cv::Point(c.x, c.y))) continue;
    const int r = std::min(roots - 1, (c.x - area.x) * roots / std::max(1, area.width));
    cells[r].members.push_back(i);
  }
  std::priority_queue<int, std::vector<int>, MoreMembers> open(MoreMembers{&cells});
  int non_empty = 0;
  for (int r = 0; r < roots; ++r) {
    if (cells[r].members.empty()) continue;
    ++non_empty;
    open.push(r);
  }
  while (non_empty < count && !open.empty()) {
    const int index = open.top();
    if (cells[index].members.size() <= 1) break;
    open.pop();
    const Cell parent = std::move(cells[index]);
    cells[index].members.clear();
    --non_empty;
    const int mx = (parent.x0 + parent.x1) / 2;
    const int my = (parent.y0 + parent.y1) / 2;
    if (mx == parent.x0 && my == parent.y0) {
      // One pixel, several candidates (only from duplicate input): it stays one cell.
      cells[index] = parent;
      ++non_empty;
      continue;
    }
    Cell quarters[4] = {{parent.x0, parent.y0, mx, my, {}, 0},
                        {mx, parent.y0, parent.x1, my, {}, 0},
                        {parent.x0, my, mx, parent.y1, {}, 0},
                        {mx, my, parent.x1, parent.y1, {}, 0}};
    for (int i : parent.members) {
      const Corner& c = corners[i];
      quarters[(c.x >= mx ? 1 : 0) + (c.y >= my ? 2 : 0)].members.push_back(i);
    }
    for (Cell& q : quarters) {
      if (q.members.empty()) continue;
      q.order = static_cast<int>(cells.size());
      cells.push_back(std::move(q));
      open.push(static_cast<int>(cells.size()) - 1);
      ++non_empty;
    }
  }
  // The strongest corner of every non-empty cell; when splitting overshot the count, the
  // cells whose best corners are strongest.
  for (const Cell& cell : cells) {
    if (cell.members.empty()) continue;
    int best = cell.members.front();
    for (int i : cell.members)
      if (corners[i].response > corners[best].response) best = i;
    kept.push_back(best);
  }
  if (static_cast<int>(kept.size()) > count) {
    std::stable_sort(kept.begin(), kept.end(),
                     [&](int a, int b) { return corners[a].response > corners[b].response; });
    kept.resize(count);
  }
  std::sort(kept.begin(), kept.end());
  return kept;
}

}  // namespace cubemap_slam
