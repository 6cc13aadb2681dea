#include "cubemap_slam/optim/pose_graph.h"

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <cmath>
#include <stdexcept>

namespace cubemap_slam {
namespace {

// Parameter blocks of a vertex: quaternion (x, y, z, w), translation, log scale.
struct Vertex {
  double q[4];
  double t[3];
  double log_s[1];
};

struct EdgeFunctor {
  explicit EdgeFunctor(const PoseGraphEdge& e) : edge(e) {}
  template <typename T>
  bool operator()(const T* qi, const T* ti, const T* si, const T* qj, const T* tj, const T* sj,
                  T* residual) const {
    using std::exp;
    const Eigen::Quaternion<T> q_i(qi[3], qi[0], qi[1], qi[2]), q_j(qj[3], qj[0], qj[1], qj[2]);
    const Eigen::Matrix<T, 3, 1> t_i(ti[0], ti[1], ti[2]), t_j(tj[0], tj[1], tj[2]);
    // S_i * S_j^-1 = (s_i / s_j, q_i q_j^*, t_i - (s_i / s_j) q_i q_j^* t_j)
    const T log_ratio = si[0] - sj[0];
    const Eigen::Quaternion<T> q_rel = q_i * q_j.conjugate();
    const Eigen::Matrix<T, 3, 1> t_rel = t_i - exp(log_ratio) * (q_rel * t_j);
    // E = measured * (S_i S_j^-1)
    const Eigen::Quaternion<T> q_m = edge.to_from_from.rotation.cast<T>();
    Eigen::Quaternion<T> q_e = q_m * q_rel;
    const Eigen::Matrix<T, 3, 1> t_e =
        T(edge.to_from_from.scale) * (q_m * t_rel) + edge.to_from_from.translation.cast<T>();
    if (q_e.w() < T(0)) q_e.coeffs() = -q_e.coeffs();
    const T w(edge.weight);
    for (int k = 0; k < 3; ++k) {
      residual[k] = w * T(2) * q_e.vec()[k];
      residual[3 + k] = w * t_e[k];
    }
    residual[6] = w * (T(std::log(edge.to_from_from.scale)) + log_ratio);
    return true;
  }
  PoseGraphEdge edge;
};

Vertex vertex_of(const cubemap::Similarity3d& s) {
  const Eigen::Quaterniond q = s.rotation.normalized();
  return {{q.x(), q.y(), q.z(), q.w()},
          {s.translation.x(), s.translation.y(), s.translation.z()},
          {std::log(s.scale)}};
}

cubemap::Similarity3d similarity_of(const Vertex& v) {
  return cubemap::Similarity3d(std::exp(v.log_s[0]),
                               Eigen::Quaterniond(v.q[3], v.q[0], v.q[1], v.q[2]),
                               Eigen::Vector3d(v.t[0], v.t[1], v.t[2]));
}

}  // namespace

Eigen::Matrix<double, 7, 1> pose_graph_residual(const PoseGraphEdge& edge,
                                                const cubemap::Similarity3d& from,
                                                const cubemap::Similarity3d& to) {
  const Vertex i = vertex_of(from), j = vertex_of(to);
  Eigen::Matrix<double, 7, 1> r;
  const EdgeFunctor functor(edge);
  functor(i.q, i.t, i.log_s, j.q, j.t, j.log_s, r.data());
  return r;
}

PoseGraphResult optimize_pose_graph(PoseGraph& graph, const PoseGraphOptions& options) {
  const size_t n = graph.poses.size();
  if (graph.fixed.size() != n) throw std::invalid_argument("optimize_pose_graph: fixed per pose");
  PoseGraphResult result;
  if (n == 0 || graph.edges.empty()) return result;
  std::vector<Vertex> vertices(n);
  for (size_t i = 0; i < n; ++i) {
    if (!(graph.poses[i].scale > 0.0))
      throw std::invalid_argument("optimize_pose_graph: a pose with scale <= 0");
    vertices[i] = vertex_of(graph.poses[i]);
  }
  ceres::Problem problem;
  std::vector<char> used(n, 0);
  for (const PoseGraphEdge& e : graph.edges) {
    if (e.from < 0 || e.to < 0 || e.from >= static_cast<int>(n) || e.to >= static_cast<int>(n) ||
        e.from == e.to)
      throw std::invalid_argument("optimize_pose_graph: an edge names no pose pair");
    Vertex& a = vertices[e.from];
    Vertex& b = vertices[e.to];
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<EdgeFunctor, 7, 4, 3, 1, 4, 3, 1>(new EdgeFunctor(e)),
        nullptr, a.q, a.t, a.log_s, b.q, b.t, b.log_s);
    used[e.from] = used[e.to] = 1;
  }
  for (size_t i = 0; i < n; ++i) {
    if (!used[i]) continue;
    problem.SetManifold(vertices[i].q, new ceres::EigenQuaternionManifold());
    if (graph.fixed[i]) {
      problem.SetParameterBlockConstant(vertices[i].q);
      problem.SetParameterBlockConstant(vertices[i].t);
    }
    if (graph.fixed[i] || options.fix_scale) problem.SetParameterBlockConstant(vertices[i].log_s);
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  result.iterations = static_cast<int>(summary.iterations.size());
  result.initial_cost = summary.initial_cost;
  result.final_cost = summary.final_cost;
  result.success = summary.IsSolutionUsable();
  if (!result.success) return result;
  for (size_t i = 0; i < n; ++i)
    if (used[i] && !graph.fixed[i]) graph.poses[i] = similarity_of(vertices[i]);
  return result;
}

}  // namespace cubemap_slam
