#include "cubemap_slam/loop/loop_correction.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unordered_map>

#include "cubemap_slam/loop/way_from.h"
#include "cubemap_slam/optim/map_optimization.h"

#include "cubemap_slam/lap_timer.h"

namespace cubemap_slam {
namespace {

std::pair<KeyFrameId, KeyFrameId> ordered(KeyFrameId a, KeyFrameId b) {
  return a < b ? std::make_pair(a, b) : std::make_pair(b, a);
}

KeyFrameId newest_of(const std::vector<KeyframeNode>& nodes) {
  return nodes.empty() ? kNoKeyframe : nodes.back().id;
}

}  // namespace

EssentialGraph build_essential_graph(const std::vector<KeyframeNode>& nodes,
                                     const std::map<KeyFrameId, cubemap::Similarity3d>& start,
                                     const std::map<KeyFrameId, cubemap::Rigid3d>& measured,
                                     const std::set<std::pair<KeyFrameId, KeyFrameId>>& new_links,
                                     KeyFrameId fixed, int min_weight,
                                     const std::function<bool(KeyFrameId, KeyFrameId)>& leave_out) {
  EssentialGraph eg;
  std::unordered_map<KeyFrameId, int> index;
  std::vector<cubemap::Similarity3d> measured_pose;
  for (const KeyframeNode& n : nodes) {
    index[n.id] = static_cast<int>(eg.keyframes.size());
    eg.keyframes.push_back(n.id);
    const auto s = start.find(n.id);
    eg.graph.poses.push_back(s != start.end() ? s->second
                                              : cubemap::Similarity3d(n.cam_from_world));
    eg.graph.fixed.push_back(n.id == fixed);
    const auto m = measured.find(n.id);
    measured_pose.push_back(m != measured.end() ? cubemap::Similarity3d(m->second)
                                                : eg.graph.poses.back());
  }
  std::set<std::pair<KeyFrameId, KeyFrameId>> added;
  const auto add = [&](KeyFrameId a, KeyFrameId b, bool from_start) {
    const auto ia = index.find(a), ib = index.find(b);
    if (a == b || ia == index.end() || ib == index.end() || !added.insert(ordered(a, b)).second)
      return;
    const auto& poses = from_start ? eg.graph.poses : measured_pose;
    PoseGraphEdge e;
    e.from = ia->second;
    e.to = ib->second;
    e.to_from_from = poses[e.to] * poses[e.from].inverse();
    eg.graph.edges.push_back(e);
  };
  // The new links across the loop first: they carry the correction.
  for (const auto& [a, b] : new_links) add(a, b, true);
  const auto joined = [&](KeyFrameId a, KeyFrameId b) { return leave_out && leave_out(a, b); };
  for (const KeyframeNode& n : nodes) {
    if (n.parent && !joined(n.id, *n.parent)) add(*n.parent, n.id, false);
    for (KeyFrameId other : n.loop_edges) add(n.id, other, false);
    for (const auto& [other, weight] : n.covisibility)
      if (weight >= min_weight && !joined(n.id, other)) add(n.id, other, false);
  }
  return eg;
}

MapCorrection essential_graph_correction(const EssentialGraph& eg,
                                         const std::vector<KeyframeNode>& nodes,
                                         const std::map<KeyFrameId, cubemap::Similarity3d>& start) {
  MapCorrection c;
  std::unordered_map<KeyFrameId, const KeyframeNode*> by_id;
  for (const KeyframeNode& n : nodes) by_id[n.id] = &n;
  for (size_t i = 0; i < eg.keyframes.size(); ++i) {
    const KeyFrameId id = eg.keyframes[i];
    const auto node = by_id.find(id);
    if (node == by_id.end()) continue;
    const auto s = start.find(id);
    const double start_scale = s != start.end() ? s->second.scale : 1.0;
    const cubemap::Similarity3d& optimised = eg.graph.poses[i];
    c.keyframes[id] = {node->second->cam_from_world, optimised.rigid_pose(),
                       optimised.scale / start_scale};
  }
  c.snapshot_newest = newest_of(nodes);
  return c;
}

LoopCorrectionStats correct_loop(Map& map, const Rig& rig, const LoopMatch& loop,
                                 const LoopCorrectionOptions& options) {
  LoopCorrectionStats stats;
  std::optional<PendingLoopGraph> pending = correct_loop_group(map, rig, loop, options, &stats);
  if (!pending) return stats;
  if (const std::optional<MapCorrection> spread = spread_loop_correction(*pending, options, &stats))
    map.apply_correction(*spread);
  return stats;
}

std::optional<MapCorrection> spread_loop_correction(PendingLoopGraph& pending,
                                                    const LoopCorrectionOptions& options,
                                                    LoopCorrectionStats* stats) {
  auto mark = std::chrono::steady_clock::now();
  PoseGraphOptions graph = options.graph;
  graph.fix_scale = graph.fix_scale || pending.rigid;
  const PoseGraphResult result = optimize_pose_graph(pending.graph.graph, graph);
  stats->graph_success = result.success;
  std::optional<MapCorrection> correction;
  if (result.success)
    correction = essential_graph_correction(pending.graph, pending.nodes, pending.start);
  stats->graph_seconds += lap_seconds(mark);
  return correction;
}

std::optional<PendingLoopGraph> correct_loop_group(Map& map, const Rig& rig, const LoopMatch& loop,
                                                   const LoopCorrectionOptions& options,
                                                   LoopCorrectionStats* out) {
  LoopCorrectionStats& stats = *out;
  auto mark = std::chrono::steady_clock::now();
  const std::optional<MapId> loop_map = map.map_of(loop.keyframe);
  if (!loop_map) return std::nullopt;
  const std::vector<KeyframeNode> before = map.pose_graph(*loop_map);
  std::map<KeyFrameId, cubemap::Rigid3d> uncorrected;
  std::map<KeyFrameId, const KeyframeNode*> node_of;
  for (const KeyframeNode& n : before) uncorrected[n.id] = n.cam_from_world, node_of[n.id] = &n;
  const auto current = node_of.find(loop.keyframe);
  if (current == node_of.end() || !node_of.count(loop.loop_keyframe)) return std::nullopt;
  stats.applied = true;

  // 1. The keyframe's covisible group moves by the loop's Sim(3), with its points; so do the
  //    keyframes made after it (tracked in its world, some still waiting for mapping to
  //    connect them: left where they were, the frames tracked on them after the correction
  //    would move twice when they are corrected later).
  //    Not the keyframes that tracking joined the revisit to before the loop: nearer the
  //    loop keyframe than the keyframe along the way, they are the loop's side.
  const WayFrom from_keyframe(before, loop.keyframe), from_loop(before, loop.loop_keyframe);
  std::set<KeyFrameId> group = {loop.keyframe};
  for (const auto& [n, weight] : current->second->covisibility)
    if (from_keyframe.to(n) <= from_loop.to(n)) group.insert(n);
  for (const KeyframeNode& n : before)
    if (n.id > loop.keyframe) group.insert(n.id);
  group.erase(loop.loop_keyframe);
  const cubemap::Rigid3d world_from_current = current->second->cam_from_world.inverse();
  std::map<KeyFrameId, cubemap::Similarity3d> corrected;
  MapCorrection move_group;
  for (KeyFrameId g : group) {
    const cubemap::Rigid3d& pose = node_of.at(g)->cam_from_world;
    const cubemap::Similarity3d s =
        cubemap::Similarity3d(pose * world_from_current) * loop.corrected_cam_from_world;
    corrected[g] = s;
    move_group.keyframes[g] = {pose, s.rigid_pose(), s.scale};
  }
  move_group.snapshot_newest = newest_of(before);
  stats.corrected_keyframes = map.apply_correction(move_group);

  // 2. Fusion: the keyframe's matched loop points replace its own; the loop side's points
  //    are fused into the whole group from its corrected poses.
  for (size_t i = 0; i < loop.loop_points.size(); ++i)
    if (loop.loop_points[i] != kNoMapPoint)
      stats.fused += map.fuse_observation(loop.loop_points[i], loop.keyframe, i);
  for (KeyFrameId g : group)
    stats.fused +=
        fuse_points_into(map, rig, g, loop.loop_side_points, options.noise, options.fusion);

  // 3. Connections; the links the fusion made across the loop.
  std::set<std::pair<KeyFrameId, KeyFrameId>> new_links;
  for (KeyFrameId g : group) {
    if (!map.has_keyframe(g)) continue;
    map.update_connections(g);
    const auto now = map.keyframe(g);
    if (!now) continue;
    const auto& old_links = node_of.at(g)->covisibility;
    // Weak new links stand in only for the loop's own pair (ORB-SLAM's rule).
    for (const auto& [n, weight] : now->covisibility)
      if (!group.count(n) && !old_links.count(n) && weight >= options.min_essential_weight)
        new_links.insert(ordered(g, n));
  }
  new_links.insert(ordered(loop.keyframe, loop.loop_keyframe));
  stats.new_links = new_links.size();
  map.add_loop_edge(loop.keyframe, loop.loop_keyframe);
  stats.correction_seconds = lap_seconds(mark);

  // 4. The essential graph spreads the correction over the map; its poses start at the
  //    group's corrected similarities and at the other keyframes' poses.
  PendingLoopGraph pending;
  pending.nodes = map.pose_graph(*loop_map);
  const std::vector<KeyframeNode>& nodes = pending.nodes;
  //    Links from before the loop between keyframes whose ways from the loop's keyframe
  //    differ by half the way round or more are a joined revisit's, measured with the drift
  //    still in: left out.
  const double way_round = from_keyframe.to(loop.loop_keyframe);
  const auto spans_the_loop = [&](KeyFrameId a, KeyFrameId b) {
    return std::isfinite(way_round) &&
           std::abs(from_keyframe.to(a) - from_keyframe.to(b)) > 0.5 * way_round;
  };
  pending.graph =
      build_essential_graph(nodes, corrected, uncorrected, new_links, loop.loop_keyframe,
                            options.min_essential_weight, spans_the_loop);
  stats.graph_keyframes = pending.graph.keyframes.size();
  stats.graph_edges = pending.graph.graph.edges.size();
  pending.start = std::move(corrected);
  pending.rigid = loop.rigid;
  stats.graph_seconds = lap_seconds(mark);
  return pending;
}

MapCorrection global_bundle_adjustment(const Map& map, MapId which, const Rig& rig,
                                       const FeatureNoise& noise, const BundleOptions& options,
                                       BundleResult* result) {
  std::vector<KeyFrameId> free = map.keyframe_ids(which);
  MapCorrection c;
  *result = BundleResult{};
  if (free.size() < 2) return c;
  const std::vector<KeyFrameId> fixed = {free.front()};
  free.erase(free.begin());
  MapBundle bundle = read_map_bundle(map, rig, free, fixed, noise);
  std::vector<cubemap::Rigid3d> before = bundle.problem.poses;
  *result = bundle_adjust(bundle.problem, options);
  if (!result->success) return c;
  for (size_t i = 0; i < bundle.keyframes.size(); ++i)
    c.keyframes[bundle.keyframes[i]] = {before[i], bundle.problem.poses[i], 1.0};
  // A stereo partner moves with its base.
  for (const MapBundle::AttachedPartner& a : bundle.partners) {
    const auto i = static_cast<size_t>(a.pose);
    c.keyframes[a.partner] = {a.cam_from_base * before[i],
                              a.cam_from_base * bundle.problem.poses[i], 1.0};
  }
  for (size_t j = 0; j < bundle.points.size(); ++j)
    c.points[bundle.points[j]] = bundle.problem.points[j];
  c.snapshot_newest = *std::max_element(bundle.keyframes.begin(), bundle.keyframes.end());
  return c;
}

}  // namespace cubemap_slam
