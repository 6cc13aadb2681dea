#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <utility>
#include <vector>

#include "cubemap/similarity3.h"
#include "cubemap_slam/loop/loop_matching.h"
#include "cubemap_slam/map/map.h"
#include "cubemap_slam/mapping/point_fusion.h"
#include "cubemap_slam/optim/bundle_adjustment.h"
#include "cubemap_slam/optim/pose_graph.h"
#include "cubemap_slam/rig.h"

namespace cubemap_slam {

struct LoopCorrectionOptions {
  FeatureNoise noise;
  FusionOptions fusion;  ///< the loop side's points into the corrected keyframes
  /// Covisibility edges of the essential graph: at least this many shared points
  /// (ORB-SLAM: 100); the spanning tree and the loop edges are always in.
  int min_essential_weight = 100;
  PoseGraphOptions graph;
  LoopCorrectionOptions() { fusion.radius_px = 4.0; }
};

struct LoopCorrectionStats {
  /// False when the loop's keyframe or loop keyframe is no longer in the map (culled after
  /// the loop was verified): nothing was moved.
  bool applied = false;
  size_t corrected_keyframes = 0;  ///< the keyframe's covisible group, moved by the Sim(3)
  size_t fused = 0;                ///< observations added or points merged
  size_t new_links = 0;            ///< covisibility edges the fusion made across the loop
  size_t graph_keyframes = 0, graph_edges = 0;
  bool graph_success = false;
  double correction_seconds = 0.0;  ///< Sim(3) propagation, fusion and connections
  double graph_seconds = 0.0;       ///< building and optimising the essential graph
};

/// The essential graph over the map's keyframes (ORB-SLAM's OptimizeEssentialGraph): its
/// poses start at `start` (the corrected similarities where given, the keyframes' poses
/// elsewhere); its edges are the spanning tree, the loop edges, covisibility edges of at
/// least min_weight shared points (measured from `measured`, the poses before the correction,
/// where given), and the `new_links` across the loop (measured from the start poses). The
/// keyframe `fixed` holds. Spanning tree and covisibility edges for which `leave_out` holds
/// are left out (correct_loop: a revisit's links that tracking made to the first visit
/// before the loop; measured before the correction, they hold the drift it removes).
struct EssentialGraph {
  PoseGraph graph;
  std::vector<KeyFrameId> keyframes;  ///< per pose
};
EssentialGraph build_essential_graph(
    const std::vector<KeyframeNode>& nodes,
    const std::map<KeyFrameId, cubemap::Similarity3d>& start,
    const std::map<KeyFrameId, cubemap::Rigid3d>& measured,
    const std::set<std::pair<KeyFrameId, KeyFrameId>>& new_links, KeyFrameId fixed, int min_weight,
    const std::function<bool(KeyFrameId, KeyFrameId)>& leave_out = {});

/// The map correction that moves every keyframe of the graph from its start similarity to
/// its optimised one (points move with their reference keyframes).
MapCorrection essential_graph_correction(const EssentialGraph& optimised,
                                         const std::vector<KeyframeNode>& nodes,
                                         const std::map<KeyFrameId, cubemap::Similarity3d>& start);

/// Closes a verified loop (ORB-SLAM's CorrectLoop): the keyframe's covisible group and the
/// keyframes newer than it move by the loop's Sim(3) with their points, the keyframe's
/// matched loop points replace its own and the loop side's points are fused into the group,
/// connections are updated and a loop edge links the two keyframes, then the essential graph
/// spreads the correction over the map.
/// Local mapping must be paused by the caller; tracking may go on.
/// = correct_loop_group, then spread_loop_correction applied to the map.
LoopCorrectionStats correct_loop(Map& map, const Rig& rig, const LoopMatch& loop,
                                 const LoopCorrectionOptions& options = {});

/// A loop half closed: its group moved, fused and connected in the map, and the essential
/// graph (built from the map's keyframes then, `nodes`) that is to spread the correction.
struct PendingLoopGraph {
  EssentialGraph graph;
  std::vector<KeyframeNode> nodes;
  std::map<KeyFrameId, cubemap::Similarity3d> start;  ///< the group's corrected similarities
  bool rigid = false;  ///< the loop's (LoopMatch::rigid): every scale held in the graph
};

/// correct_loop's first part, in the map: everything but the essential graph's optimisation,
/// which it returns (nullopt when nothing was moved: stats->applied false).
std::optional<PendingLoopGraph> correct_loop_group(Map& map, const Rig& rig, const LoopMatch& loop,
                                                   const LoopCorrectionOptions& options,
                                                   LoopCorrectionStats* stats);

/// correct_loop's second part, without the map: the essential graph optimised, as the
/// correction to apply (nullopt when the optimisation failed). The map may change meanwhile
/// (tracking's keyframes and points follow the correction through apply_correction), so the
/// loop closer runs it with tracking going on.
std::optional<MapCorrection> spread_loop_correction(PendingLoopGraph& pending,
                                                    const LoopCorrectionOptions& options,
                                                    LoopCorrectionStats* stats);

/// Global bundle adjustment of a snapshot of one map of the atlas, `which` (every keyframe
/// free but its oldest, every point), returned as a correction to apply: keyframes and points
/// added meanwhile follow through the spanning tree and their reference keyframes (ORB-SLAM's
/// merge after its global BA). `result` receives the solver's outcome; an empty correction
/// when it failed.
MapCorrection global_bundle_adjustment(const Map& map, MapId which, const Rig& rig,
                                       const FeatureNoise& noise, const BundleOptions& options,
                                       BundleResult* result);

}  // namespace cubemap_slam
