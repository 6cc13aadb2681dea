#pragma once

#include <cstddef>
#include <string>

#include "cubemap_slam/loop/loop_matching.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/tracking/camera_reach.h"

namespace cubemap_slam {

/// The camera's reach between two maps of the atlas, as a check of a merge: no way along the
/// trajectory joins two maps (the loop's drift bound has nothing to measure), but the run
/// went from one to the other at known times. Where tracking handed over from one map to the
/// other (the keyframe made last in one, the next made in the other), the merge's Sim(3) must
/// put the two keyframes no farther apart than the camera could have gone meanwhile:
/// the reach of its top speed around the hand-over over the time between them (ReachModel,
/// as the tracker's relocalization). A look-alike place (a street whose buildings stand
/// again farther on) verifies as well as the true one, but puts the new map's start where the
/// camera could not have been.
struct MergeReachOptions {
  bool enabled = true;
  ReachModel reach;
  /// The top speed is taken over this many keyframes of each map on its side of the hand-over.
  size_t speed_keyframes = 6;
};

struct MergeReach {
  bool within = true;
  size_t handovers = 0;  ///< hand-overs between the two maps checked
  double worst = 0.0;    ///< the largest distance over reach (within: <= 1)
  std::string note;      ///< when not within: the hand-over beyond reach
};

/// Checks a match between keyframes of two maps (match.keyframe's and match.loop_keyframe's).
/// Only keyframes made in this run count (ids from `first_of_run`: a loaded map's keyframes
/// have times of another run); without a hand-over between the two maps the merge is within.
MergeReach check_merge_reach(const Map& map, const LoopMatch& match, KeyFrameId first_of_run,
                             const MergeReachOptions& options = {});

}  // namespace cubemap_slam
