#pragma once

#include <memory>
#include <mutex>
#include <set>
#include <unordered_map>
#include <vector>

#include "cubemap_slam/features/orb_extractor.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/place/bow_vector.h"
#include "cubemap_slam/place/vocabulary.h"

namespace cubemap_slam {

/// What place recognition keeps of a keyframe: its bag of words and direct index.
struct KeyframeWords {
  KeyFrameId id = 0;
  BowVector bow;
  FeatureVector features;
};

/// The depth below the root of the direct index's nodes for a vocabulary: 2 (ORB-SLAM's
/// 4 levels up from 6-level leaves), less for shallower trees.
int direct_index_depth(const Vocabulary& vocabulary);

/// A set of features in words: its bag of words and its direct index.
KeyframeWords words_of(const Vocabulary& vocabulary, const FrameFeatures& features,
                       KeyFrameId id = 0);

struct RelocalizationQueryOptions {
  double min_shared_ratio = 0.8;  ///< of the best candidate's shared-word count (ORB-SLAM)
  size_t group_size = 10;         ///< covisible keyframes whose scores add up per group
  double min_group_ratio = 0.75;  ///< of the best group's accumulated score
  size_t max_candidates = 10;     ///< best groups' best keyframes returned, best first
};

/// A keyframe proposed by the database, with its own and its group's score.
struct PlaceCandidate {
  KeyFrameId keyframe = 0;
  double score = 0.0;        ///< L1 score of the query against this keyframe
  double group_score = 0.0;  ///< summed over the covisible group it leads
  size_t shared_words = 0;
};

/// The inverted file of the map's keyframes: word -> keyframes that contain it, and each
/// keyframe's words. Thread-safe: one mutex of its own guards it; no member holds it while
/// calling into the Map (the map's lock is never taken inside the database's).
class KeyframeDatabase {
 public:
  explicit KeyframeDatabase(const Vocabulary& vocabulary);

  const Vocabulary& vocabulary() const { return vocabulary_; }
  /// Adds or replaces a keyframe's entry.
  void add(KeyframeWords words);
  /// Adds or replaces a keyframe's words outside the inverted file: words() serves them (for
  /// guided matching), no query proposes the keyframe (a rig's partner camera: place
  /// recognition holds the tracked camera's keyframes).
  void add_unindexed(KeyframeWords words);
  /// Computes a keyframe's words from its features and adds them.
  void add_keyframe(KeyFrameId kf, const FrameFeatures& features);
  /// Removes a keyframe (nothing happens for an unknown id).
  void erase(KeyFrameId kf);
  void clear();
  /// The keyframes queries can propose (unindexed entries not counted).
  size_t size() const;
  /// The entry of a keyframe, if it has one (indexed or not).
  std::shared_ptr<const KeyframeWords> words(KeyFrameId kf) const;

  /// Relocalization candidates for a frame's bag of words (ORB-SLAM's
  /// DetectRelocalizationCandidates): keyframes sharing at least min_shared_ratio of the
  /// best shared-word count, scored, their scores summed over their best covisible
  /// keyframes in `map`, and of every group above min_group_ratio of the best, its best
  /// keyframe. Keyframes no longer in the map are left out.
  std::vector<PlaceCandidate> relocalization_candidates(
      const BowVector& query, const Map& map, const RelocalizationQueryOptions& options = {}) const;

  /// Loop candidates for keyframe `kf` (ORB-SLAM's DetectLoopCandidates): as
  /// relocalization_candidates, over the keyframes older than kf (a smaller id) not in
  /// `excluded` (its covisible neighbours), and only those scoring at least `min_score`
  /// against kf's words (the lowest score of its neighbours). A loop joins a keyframe to a
  /// place mapped before it: a loop closing thread behind tracking finds the newer side of a
  /// revisit when it comes to it. Empty when kf has no entry.
  std::vector<PlaceCandidate> loop_candidates(KeyFrameId kf, const std::set<KeyFrameId>& excluded,
                                              double min_score, const Map& map,
                                              const RelocalizationQueryOptions& options = {}) const;

 private:
  /// Keyframes below id `below` sharing words with the query (not in `excluded`), scored,
  /// then grouped.
  std::vector<PlaceCandidate> candidates(const BowVector& query,
                                         const std::set<KeyFrameId>& excluded, KeyFrameId below,
                                         double min_score, const Map& map,
                                         const RelocalizationQueryOptions& options) const;
  /// Takes an entry's keyframe out of the inverted lists of its words (mutex held).
  void unlink_locked(const KeyframeWords& entry);

  const Vocabulary& vocabulary_;
  mutable std::mutex mutex_;
  std::vector<std::vector<KeyFrameId>> inverted_;  ///< per word
  std::unordered_map<KeyFrameId, std::shared_ptr<const KeyframeWords>> entries_;  ///< indexed
  std::unordered_map<KeyFrameId, std::shared_ptr<const KeyframeWords>> unindexed_;
};

}  // namespace cubemap_slam
