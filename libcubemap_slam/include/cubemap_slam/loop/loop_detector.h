#pragma once

#include <cstddef>
#include <set>
#include <vector>

#include "cubemap_slam/map/map.h"
#include "cubemap_slam/place/keyframe_database.h"

namespace cubemap_slam {

struct LoopDetectionOptions {
  /// Consecutive keyframes whose candidate groups overlap before a candidate counts
  /// (ORB-SLAM: 3).
  size_t min_consistency = 3;
  size_t min_map_keyframes = 10;     ///< no loop is sought in a smaller map (ORB-SLAM: 10)
  size_t keyframes_after_loop = 10;  ///< nor this few keyframes after the last loop closed
  RelocalizationQueryOptions query;  ///< shared-word ratio, group size and group ratio
};

/// What detection found for one keyframe.
struct LoopDetection {
  std::vector<KeyFrameId> candidates;  ///< consistent candidates, best group first
  /// Consistent candidates in other maps of the atlas (a place of the keyframe's map seen in
  /// another map: a merge), best group first; sought also while the keyframe's own map is
  /// too small for loops.
  std::vector<KeyFrameId> merge_candidates;
  size_t database_candidates = 0;  ///< proposed by the database before the consistency test
  double min_score = 0.0;          ///< the lowest score of the keyframe's older neighbours
  /// The keyframe made before tracking was lost heads the candidates: this keyframe is the
  /// first after a relocalization far along the way from it.
  bool after_relocalization = false;
};

/// Loop detection by words (ORB-SLAM's DetectLoop): the database's keyframes older than the
/// new keyframe that score at least as well against it as its own worst older neighbour, its
/// neighbours excluded, grouped by covisibility; a candidate counts once its group (it and its
/// covisible keyframes) overlapped the groups of min_consistency consecutive keyframes. Its
/// neighbours are its covisible keyframes but those of a revisit tracking joined to the first
/// visit before a loop closed it (WayFrom::joins_a_revisit). The first keyframe after a
/// relocalization that joined such a revisit also gets the keyframe made before the loss as
/// a candidate, words and consistency aside: the two saw nearly the same, each in its map.
/// Keeps the groups of the previous keyframe between calls; one thread calls it.
class LoopDetector {
 public:
  /// Keeps references, which must outlive the detector.
  LoopDetector(const Map& map, const KeyframeDatabase& database,
               const LoopDetectionOptions& options = {});

  /// Examines the next keyframe (in processing order). `last_loop` is the keyframe that
  /// closed the previous loop, if any.
  LoopDetection detect(KeyFrameId kf, std::optional<KeyFrameId> last_loop);
  /// Forgets the consistency groups (after a map reset or a closed loop).
  void reset() { groups_.clear(); }

 private:
  struct ConsistentGroup {
    std::set<KeyFrameId> members;
    size_t consistency = 0;
  };
  const Map& map_;
  const KeyframeDatabase& database_;
  LoopDetectionOptions options_;
  std::vector<ConsistentGroup> groups_;
};

}  // namespace cubemap_slam
