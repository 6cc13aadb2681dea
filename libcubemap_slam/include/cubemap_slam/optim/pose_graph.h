#pragma once

#include <vector>

#include "cubemap/similarity3.h"

namespace cubemap_slam {

/// A relative measurement between two poses of a pose graph: to_from_from = S_to * S_from^-1
/// of the (cam_from_world) similarities, as it should hold.
struct PoseGraphEdge {
  int from = 0;
  int to = 0;
  cubemap::Similarity3d to_from_from;
  double weight = 1.0;  ///< multiplies the residual
};

/// Poses as similarities cam_from_world (a monocular map's scale drifts), the ones marked
/// fixed held, and their edges.
struct PoseGraph {
  std::vector<cubemap::Similarity3d> poses;
  std::vector<char> fixed;
  std::vector<PoseGraphEdge> edges;
};

struct PoseGraphOptions {
  int max_iterations = 20;  ///< ORB-SLAM's essential graph: 20
  bool fix_scale = false;   ///< every scale held at its start (a rigid pose graph)
};

struct PoseGraphResult {
  bool success = false;
  int iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0;
};

/// The residual of an edge at poses S_from, S_to: E = to_from_from * S_from * S_to^-1 (the
/// identity when the edge holds) as (2 vec(q_E), t_E, log s_E), times the weight.
Eigen::Matrix<double, 7, 1> pose_graph_residual(const PoseGraphEdge& edge,
                                                const cubemap::Similarity3d& from,
                                                const cubemap::Similarity3d& to);

/// Optimises the free poses of the graph in place (Ceres, sparse Cholesky; autodiff Sim(3)
/// residuals, quaternions on their manifold, scales as logarithms).
PoseGraphResult optimize_pose_graph(PoseGraph& graph, const PoseGraphOptions& options = {});

}  // namespace cubemap_slam
