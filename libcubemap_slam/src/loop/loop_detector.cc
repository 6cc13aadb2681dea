#include "cubemap_slam/loop/loop_detector.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>

#include "cubemap_slam/loop/way_from.h"

namespace cubemap_slam {

LoopDetector::LoopDetector(const Map& map, const KeyframeDatabase& database,
                           const LoopDetectionOptions& options)
    : map_(map), database_(database), options_(options) {}

LoopDetection LoopDetector::detect(KeyFrameId kf, std::optional<KeyFrameId> last_loop) {
  LoopDetection detection;
  const std::optional<MapId> own_map = map_.map_of(kf);
  if (!own_map) return detection;
  const bool after_loop = last_loop && kf < *last_loop + options_.keyframes_after_loop;
  const bool loops = !after_loop && map_.num_keyframes(*own_map) >= options_.min_map_keyframes;
  const bool merges = !after_loop && map_.num_keyframes(*own_map) < map_.num_keyframes();
  if (!loops && !merges) {
    groups_.clear();
    return detection;
  }
  const auto words = database_.words(kf);
  if (!words) return detection;
  // Its neighbours on the way: covisible keyframes, but not those of a revisit that tracking
  // joined to the first visit before a loop closed it (their drift is still to correct).
  const std::vector<KeyframeNode> graph = map_.pose_graph(*own_map);
  const WayFrom way(graph, kf);
  std::vector<KeyFrameId> neighbours;
  for (KeyFrameId n : map_.best_covisible(kf, 1000))
    if (!way.joins_a_revisit(n)) neighbours.push_back(n);
  // The lowest similarity of the keyframe to its older neighbours: a loop must score at least
  // that. (Newer ones are there when this thread runs behind tracking; they see further on
  // and would lower the bar as the lag grows.)
  double min_score = std::numeric_limits<double>::infinity();
  for (KeyFrameId n : neighbours) {
    if (n > kf) continue;
    if (const auto other = database_.words(n))
      min_score = std::min(min_score, Vocabulary::score(words->bow, other->bow));
  }
  if (!std::isfinite(min_score)) min_score = 0.0;
  detection.min_score = min_score;
  const std::set<KeyFrameId> excluded(neighbours.begin(), neighbours.end());
  const std::vector<PlaceCandidate> candidates =
      database_.loop_candidates(kf, excluded, min_score, map_, options_.query);
  detection.database_candidates = candidates.size();

  // Consistency: a candidate's group must overlap a group of the previous keyframes.
  std::vector<ConsistentGroup> current;
  std::vector<char> previous_extended(groups_.size(), 0);
  for (const PlaceCandidate& c : candidates) {
    ConsistentGroup group;
    group.members.insert(c.keyframe);
    for (KeyFrameId n : map_.best_covisible(c.keyframe, 1000)) group.members.insert(n);
    bool enough = false, consistent_with_any = false;
    for (size_t g = 0; g < groups_.size(); ++g) {
      const bool overlap = std::any_of(group.members.begin(), group.members.end(),
                                       [&](KeyFrameId m) { return groups_[g].members.count(m); });
      if (!overlap) continue;
      consistent_with_any = true;
      const size_t consistency = groups_[g].consistency + 1;
      if (!previous_extended[g]) {
        current.push_back({group.members, consistency});
        previous_extended[g] = 1;
      }
      if (consistency >= options_.min_consistency && !enough) {
        // A loop closes within the keyframe's own map; a candidate in another map is a merge.
        if (map_.map_of(c.keyframe) == own_map) {
          if (loops) detection.candidates.push_back(c.keyframe);
        } else if (merges) {
          detection.merge_candidates.push_back(c.keyframe);
        }
        enough = true;
      }
    }
    if (!consistent_with_any) current.push_back({group.members, 0});
  }
  groups_ = std::move(current);
  // The first keyframe after a relocalization that placed the camera far along the way from
  // where it was lost (a revisit found by relocalization, not by tracking on): the keyframe
  // made before the loss saw nearly what it sees, with the drift of the way round between
  // them. It is tried first, whatever its words scored.
  const auto node =
      std::find_if(graph.begin(), graph.end(), [&](const KeyframeNode& n) { return n.id == kf; });
  if (loops && node != graph.end() && node != graph.begin() && node->relocalized_against) {
    const KeyFrameId before_loss = std::prev(node)->id;
    if (way.joins_a_revisit(before_loss) &&
        std::find(detection.candidates.begin(), detection.candidates.end(), before_loss) ==
            detection.candidates.end()) {
      detection.candidates.insert(detection.candidates.begin(), before_loss);
      detection.after_relocalization = true;
    }
  }
  return detection;
}

}  // namespace cubemap_slam
