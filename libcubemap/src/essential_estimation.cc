#include "cubemap/essential_estimation.h"

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <opengv/relative_pose/CentralRelativeAdapter.hpp>
#include <opengv/relative_pose/methods.hpp>

#include "cubemap/triangulation.h"

#include <limits>

namespace cubemap {
namespace {

// The essential matrix scaled to singular values (1, 1, 0), the scale of a unit translation.
Eigen::Matrix3d normalized_essential(const Eigen::Matrix3d& e) {
  const double norm = e.norm();
  return norm > 0.0 ? Eigen::Matrix3d(e * (std::sqrt(2.0) / norm)) : e;
}

// The decomposition of `essential` that puts most of the given correspondences in front of
// both views.
EpipolarModel model_by_cheirality(const Eigen::Matrix3d& essential,
                                  const std::vector<BearingCorrespondence>& data,
                                  const std::vector<size_t>& sample, const FaceViews& faces) {
  EpipolarModel model;
  model.essential = normalized_essential(essential);
  int best_count = -1;
  for (const Rigid3d& pose : decompose_essential(model.essential)) {
    int count = 0;
    for (size_t i : sample) {
      count +=
          triangulate_two_view(pose, data[i], faces, TriangulationMethod::kMidpoint).in_front();
    }
    if (count > best_count) {
      best_count = count;
      model.cam2_from_cam1 = pose;
    }
  }
  return model;
}

class EssentialEstimator {
 public:
  using Model = EpipolarModel;

  EssentialEstimator(const std::vector<BearingCorrespondence>& data,
                     const EpipolarInlierMetric& metric, const EssentialRansacOptions& options)
      : data_(data), metric_(metric), options_(options) {
    // OpenGV's E satisfies f1^T E f2 = 0 with (R, t) of its viewpoint 2 in viewpoint 1: giving
    // it our view 2 as its viewpoint 1 yields our convention r2^T E r1 = 0, cam2_from_cam1.
    for (const BearingCorrespondence& c : data) {
      opengv_first_.push_back(c.view2.bearing);
      opengv_second_.push_back(c.view1.bearing);
    }
    // A fixed, evenly spread preview subset to choose among a sample's minimal solutions.
    const size_t step = std::max<size_t>(1, data.size() / kPreviewSize);
    for (size_t i = 0; i < data.size() && preview_.size() < kPreviewSize; i += step) {
      preview_.push_back(i);
    }
  }

  size_t sample_size() const { return options_.solver == EssentialSolver::kEightPoint ? 8 : 5; }
  size_t num_data() const { return data_.size(); }

  void generate_models(const std::vector<size_t>& sample, std::vector<Model>* models) const {
    opengv::relative_pose::CentralRelativeAdapter adapter(opengv_first_, opengv_second_);
    const std::vector<int> indices(sample.begin(), sample.end());
    std::vector<Eigen::Matrix3d> essentials;
    switch (options_.solver) {
      case EssentialSolver::kNister5pt:
        for (const auto& e : opengv::relative_pose::fivept_nister(adapter, indices)) {
          essentials.push_back(e);
        }
        break;
      case EssentialSolver::kStewenius5pt:
        for (const auto& e : opengv::relative_pose::fivept_stewenius(adapter, indices)) {
          essentials.push_back(e.real());
        }
        break;
      case EssentialSolver::kEightPoint:
        essentials.push_back(opengv::relative_pose::eightpt(adapter, indices));
        break;
    }
    // Keep the solution that fits the preview subset best: one model per sample, as
    // OpenGV's SacProblem does, instead of scoring up to ten on all data. The inlier test
    // needs only E; the pose is decomposed for the chosen one alone.
    double best_preview = std::numeric_limits<double>::infinity();
    const Eigen::Matrix3d* chosen = nullptr;
    EpipolarModel candidate;
    for (const Eigen::Matrix3d& e : essentials) {
      if (!e.allFinite() || e.norm() == 0.0) continue;
      candidate.essential = normalized_essential(e);
      double cost = 0.0;
      for (size_t i : preview_) cost += metric_.truncated_cost(candidate, data_[i]);
      if (cost < best_preview) {
        best_preview = cost;
        chosen = &e;
      }
    }
    if (chosen) models->assign(1, model_by_cheirality(*chosen, data_, sample, metric_.faces()));
  }

  // LO-RANSAC's step: the linear eight-point fit on up to kLocalSize of the best model's
  // inliers, spread over the data (a minimal sample's noise leaves its inlier count low).
  bool local_optimize(const Model& best, Model* improved) const {
    std::vector<int> inliers;
    for (size_t i = 0; i < data_.size(); ++i)
      if (metric_.is_inlier(best, data_[i])) inliers.push_back(static_cast<int>(i));
    if (inliers.size() < 16) return false;
    std::vector<int> subset;
    const double step = std::max(1.0, static_cast<double>(inliers.size()) / kLocalSize);
    for (double at = 0.0; at < inliers.size() && subset.size() < kLocalSize; at += step)
      subset.push_back(inliers[static_cast<size_t>(at)]);
    opengv::relative_pose::CentralRelativeAdapter adapter(opengv_first_, opengv_second_);
    const Eigen::Matrix3d e = opengv::relative_pose::eightpt(adapter, subset);
    if (!e.allFinite() || e.norm() == 0.0) return false;
    const std::vector<size_t> chosen(subset.begin(), subset.end());
    *improved = model_by_cheirality(e, data_, chosen, metric_.faces());
    return true;
  }

  double score_model(const Model& model, double bail_out, size_t* num_inliers) const {
    const double bound = metric_.threshold().chi2;
    double score = 0.0;
    *num_inliers = 0;
    for (const BearingCorrespondence& c : data_) {
      const double cost = metric_.truncated_cost(model, c);
      *num_inliers += cost < 2.0 * bound;
      score += cost;
      if (score > bail_out) return score;  // costs only grow: this model cannot win
    }
    return score;
  }

  void refine_model(Model* model) const {
    if (!options_.refine) return;
    // Two rounds: refine on the inliers, re-select them, refine again.
    for (int round = 0; round < 2; ++round) {
      std::vector<char> use(data_.size());
      for (size_t i = 0; i < data_.size(); ++i) use[i] = metric_.is_inlier(*model, data_[i]);
      *model = refine_relative_pose(*model, data_, use, metric_, options_.refine_max_iterations);
    }
  }

 private:
  const std::vector<BearingCorrespondence>& data_;
  const EpipolarInlierMetric& metric_;
  const EssentialRansacOptions& options_;
  static constexpr size_t kPreviewSize = 32;
  static constexpr size_t kLocalSize = 128;
  std::vector<size_t> preview_;
  opengv::bearingVectors_t opengv_first_;
  opengv::bearingVectors_t opengv_second_;
};

// Angles of both bearings to their epipolar planes, times focal / sigma of their faces.
struct EpipolarAngleCost {
  EpipolarAngleCost(const Eigen::Vector3d& r1, const Eigen::Vector3d& r2, double w1, double w2)
      : r1(r1), r2(r2), w1(w1), w2(w2) {}

  template <typename T>
  bool operator()(const T* q, const T* t, T* residual) const {
    const Eigen::Quaternion<T> rotation(q[3], q[0], q[1], q[2]);
    const Eigen::Matrix<T, 3, 1> translation(t[0], t[1], t[2]);
    Eigen::Matrix<T, 3, 3> tx;
    tx << T(0), -translation.z(), translation.y(), translation.z(), T(0), -translation.x(),
        -translation.y(), translation.x(), T(0);
    const Eigen::Matrix<T, 3, 3> e = tx * rotation.toRotationMatrix();
    const Eigen::Matrix<T, 3, 1> a = r1.cast<T>(), b = r2.cast<T>();
    const Eigen::Matrix<T, 3, 1> n2 = e * a;
    const Eigen::Matrix<T, 3, 1> n1 = e.transpose() * b;
    const T eps(1e-15);
    residual[0] = T(w2) * b.dot(n2) / (n2.norm() + eps);
    residual[1] = T(w1) * a.dot(n1) / (n1.norm() + eps);
    return true;
  }

  Eigen::Vector3d r1, r2;
  double w1, w2;
};

}  // namespace

void EssentialRansacOptions::validate() const {
  ransac.validate();
  if (refine_max_iterations < 0) {
    throw std::invalid_argument("EssentialRansacOptions.refine_max_iterations must be >= 0");
  }
}

EpipolarModel epipolar_model_from_pose(const Rigid3d& cam2_from_cam1) {
  Rigid3d pose = cam2_from_cam1;
  const double norm = pose.translation.norm();
  if (norm > 0.0) pose.translation /= norm;
  return EpipolarModel{essential_from_pose(pose), pose};
}

EpipolarModel refine_relative_pose(const EpipolarModel& model,
                                   const std::vector<BearingCorrespondence>& data,
                                   const std::vector<char>& use, const EpipolarInlierMetric& metric,
                                   int max_iterations) {
  // Quaternion stored as (x, y, z, w) for ceres::EigenQuaternionManifold.
  const Eigen::Quaterniond q0 = model.cam2_from_cam1.rotation.normalized();
  double q[4] = {q0.x(), q0.y(), q0.z(), q0.w()};
  Eigen::Vector3d t = model.cam2_from_cam1.translation.normalized();
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  int used = 0;
  const InlierThreshold& threshold = metric.threshold();
  for (size_t i = 0; i < data.size(); ++i) {
    if (!use[i]) continue;
    const BearingCorrespondence& c = data[i];
    const double w1 = metric.faces()[c.view1.face].focal / threshold.sigma_at(c.view1.level);
    const double w2 = metric.faces()[c.view2.face].focal / threshold.sigma_at(c.view2.level);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<EpipolarAngleCost, 2, 4, 3>(new EpipolarAngleCost(
            c.view1.bearing.normalized(), c.view2.bearing.normalized(), w1, w2)),
        new ceres::HuberLoss(std::sqrt(threshold.chi2)), q, t.data());
    ++used;
  }
  if (used < 5 || max_iterations == 0) return model;
  problem.SetManifold(q, new ceres::EigenQuaternionManifold);
  problem.SetManifold(t.data(), new ceres::SphereManifold<3>);
  ceres::Solver::Options options;
  options.max_num_iterations = max_iterations;
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  options.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  if (!summary.IsSolutionUsable()) return model;
  return epipolar_model_from_pose(Rigid3d(Eigen::Quaterniond(q[3], q[0], q[1], q[2]), t));
}

EssentialResult estimate_essential(const std::vector<BearingCorrespondence>& correspondences,
                                   const EpipolarInlierMetric& metric,
                                   const EssentialRansacOptions& options) {
  options.validate();
  for (const BearingCorrespondence& c : correspondences) {
    if (!c.view1.bearing.allFinite() || !c.view2.bearing.allFinite()) {
      throw std::invalid_argument("estimate_essential: a bearing is not finite");
    }
  }
  EssentialResult result;
  const EssentialEstimator estimator(correspondences, metric, options);
  result.stats = ransac(estimator, options.ransac, &result.model);
  result.success =
      result.stats.num_inliers >= estimator.sample_size() && result.model.essential.allFinite();
  result.inliers.assign(correspondences.size(), 0);
  if (result.success) {
    for (size_t i = 0; i < correspondences.size(); ++i) {
      result.inliers[i] = metric.is_inlier(result.model, correspondences[i]);
    }
  }
  return result;
}

}  // namespace cubemap
