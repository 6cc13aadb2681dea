#include "cubemap/generalized_relative_pose.h"

#include <ceres/ceres.h>
#include <ceres/manifold.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <opengv/relative_pose/NoncentralRelativeAdapter.hpp>
#include <opengv/relative_pose/methods.hpp>
#include <stdexcept>
#include <string>

#include "cubemap/essential_estimation.h"

namespace cubemap {
namespace {

bool is_rotation(const Eigen::Matrix3d& r) {
  return r.allFinite() && (r * r.transpose() - Eigen::Matrix3d::Identity()).norm() < 1e-6 &&
         r.determinant() > 0.0;
}

/// OpenGV's (R, t) of viewpoint 2 in viewpoint 1 (R rotates 2 into 1, t the origin of 2 seen
/// from 1) as body2_from_body1.
bool body2_from_opengv(const Eigen::Matrix3d& r, const Eigen::Vector3d& t, Rigid3d* pose) {
  if (!is_rotation(r) || !t.allFinite()) return false;
  *pose = Rigid3d(r, t).inverse();
  return true;
}

/// The angles of a correspondence's two bearings to their epipolar planes (sines, weighted)
/// for the rig moved by body2_from_body1 = (q (x, y, z, w), t): camera a in frame 1, camera b
/// in frame 2, E = [t_ab]x R_ab of cam_b(2)_from_cam_a(1).
struct RigEpipolarAngleCost {
  RigEpipolarAngleCost(const Rigid3d& cam_a_from_body, const Rigid3d& cam_b_from_body,
                       const Eigen::Vector3d& r1, const Eigen::Vector3d& r2, double w1, double w2)
      : body_from_cam_a(cam_a_from_body.inverse()),
        cam_b_from_body(cam_b_from_body),
        r1(r1),
        r2(r2),
        w1(w1),
        w2(w2) {}

  template <typename T>
  bool operator()(const T* q, const T* t, T* residual) const {
    const Eigen::Quaternion<T> rotation(q[3], q[0], q[1], q[2]);
    const Eigen::Matrix<T, 3, 1> translation(t[0], t[1], t[2]);
    const Eigen::Quaternion<T> qa = body_from_cam_a.rotation.cast<T>();
    const Eigen::Quaternion<T> qb = cam_b_from_body.rotation.cast<T>();
    const Eigen::Matrix<T, 3, 3> r_ab = (qb * rotation * qa).toRotationMatrix();
    const Eigen::Matrix<T, 3, 1> t_ab =
        qb * (rotation * body_from_cam_a.translation.cast<T>() + translation) +
        cam_b_from_body.translation.cast<T>();
    const Eigen::Matrix<T, 3, 1> a = r1.cast<T>(), b = r2.cast<T>();
    const Eigen::Matrix<T, 3, 1> n2 = t_ab.cross(r_ab * a);              // plane normal in camera b
    const Eigen::Matrix<T, 3, 1> n1 = r_ab.transpose() * t_ab.cross(b);  // in camera a
    const T eps(1e-15);
    residual[0] = T(w2) * b.dot(n2) / (n2.norm() + eps);
    residual[1] = T(w1) * a.dot(n1) / (n1.norm() + eps);
    return true;
  }

  Rigid3d body_from_cam_a, cam_b_from_body;
  Eigen::Vector3d r1, r2;
  double w1, w2;
};

/// Below this baseline (the rig's unit) two camera positions count as one.
constexpr double kSameCentre = 1e-9;

class GeneralizedRelativePoseEstimator {
 public:
  using Model = Rigid3d;

  GeneralizedRelativePoseEstimator(const std::vector<BearingCorrespondence>& data,
                                   const RigFaceViews& faces, const EpipolarInlierMetric& metric,
                                   const GeneralizedRelativePoseOptions& options)
      : data_(data), faces_(faces), metric_(metric), options_(options) {
    for (const Rigid3d& cam_from_body : faces.cam_from_body) {
      const Rigid3d body_from_cam = cam_from_body.inverse();
      offsets_.push_back(body_from_cam.translation);
      rotations_.push_back(body_from_cam.rotation_matrix());
    }
    for (const BearingCorrespondence& c : data) {
      bearings1_.push_back(c.view1.bearing.normalized());
      bearings2_.push_back(c.view2.bearing.normalized());
      cameras1_.push_back(faces.camera(c.view1.face));
      cameras2_.push_back(faces.camera(c.view2.face));
    }
  }

  size_t sample_size() const {
    return options_.solver == GeneralizedRelativePoseSolver::kSeventeenPoint ? 17 : 8;
  }
  size_t num_data() const { return data_.size(); }

  void generate_models(const std::vector<size_t>& sample, std::vector<Model>* models) const {
    opengv::relative_pose::NoncentralRelativeAdapter adapter = make_adapter();
    const std::vector<int> indices(sample.begin(), sample.end());
    Rigid3d pose;
    if (options_.solver == GeneralizedRelativePoseSolver::kSeventeenPoint) {
      const opengv::transformation_t t = opengv::relative_pose::seventeenpt(adapter, indices);
      if (!body2_from_opengv(t.block<3, 3>(0, 0), t.col(3), &pose)) return;
    } else {
      // OpenGV's R12 rotates viewpoint 2 into viewpoint 1: body1_from_body2.
      adapter.setR12(options_.rotation_prior.conjugate().toRotationMatrix());
      opengv::geOutput_t output;
      const opengv::rotation_t r = opengv::relative_pose::ge(adapter, indices, output);
      if (!(std::abs(output.translation[3]) > 1e-12)) return;
      const Eigen::Vector3d t = output.translation.head<3>() / output.translation[3];
      if (!body2_from_opengv(r, t, &pose)) return;
    }
    models->push_back(pose);
  }

  double score_model(const Model& pose, double bail_out, size_t* num_inliers) const {
    const std::vector<EpipolarModel> pairs = pair_models(pose);
    const double bound = metric_.threshold().chi2;
    double score = 0.0;
    *num_inliers = 0;
    for (size_t i = 0; i < data_.size(); ++i) {
      const double cost = truncated_cost(pairs, i);
      *num_inliers += cost < 2.0 * bound;
      score += cost;
      if (score > bail_out) return score;
    }
    return score;
  }

  /// Two rounds: refine on the inliers, re-select them, refine again.
  void refine_model(Model* pose) const {
    if (!options_.refine) return;
    for (int round = 0; round < 2; ++round) *pose = refine(*pose, inliers(*pose, nullptr));
  }

  std::vector<char> inliers(const Model& pose, size_t* count) const {
    const std::vector<EpipolarModel> pairs = pair_models(pose);
    const double bound = metric_.threshold().chi2;
    std::vector<char> flags(data_.size(), 0);
    size_t n = 0;
    for (size_t i = 0; i < data_.size(); ++i) {
      flags[i] = truncated_cost(pairs, i) < 2.0 * bound;
      n += flags[i];
    }
    if (count) *count = n;
    return flags;
  }

 private:
  /// Minimises the robust (Huber) sum of each inlier's two bearing-to-epipolar-plane angles
  /// (in face pixels over sigma) on its cameras' pair, over the rig's 6-DoF motion: the
  /// cross-camera pairs fix the translation's length. Pairs whose centres coincide carry no
  /// translation and are left out.
  Rigid3d refine(const Rigid3d& pose, const std::vector<char>& use) const {
    const std::vector<EpipolarModel> pairs = pair_models(pose);
    const size_t n = faces_.num_cameras();
    const Eigen::Quaterniond q0 = pose.rotation.normalized();
    double q[4] = {q0.x(), q0.y(), q0.z(), q0.w()};
    Eigen::Vector3d t = pose.translation;
    ceres::Problem::Options problem_options;
    problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    const InlierThreshold& threshold = metric_.threshold();
    size_t used = 0;
    for (size_t i = 0; i < data_.size(); ++i) {
      const size_t a = static_cast<size_t>(cameras1_[i]), b = static_cast<size_t>(cameras2_[i]);
      if (!use[i] || pairs[a * n + b].cam2_from_cam1.translation.squaredNorm() == 0.0) continue;
      const BearingCorrespondence& c = data_[i];
      const double w1 = metric_.faces()[c.view1.face].focal / threshold.sigma_at(c.view1.level);
      const double w2 = metric_.faces()[c.view2.face].focal / threshold.sigma_at(c.view2.level);
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<RigEpipolarAngleCost, 2, 4, 3>(
              new RigEpipolarAngleCost(faces_.cam_from_body[a], faces_.cam_from_body[b],
                                       bearings1_[i], bearings2_[i], w1, w2)),
          new ceres::HuberLoss(std::sqrt(threshold.chi2)), q, t.data());
      ++used;
    }
    if (used < sample_size()) return pose;
    problem.SetManifold(q, new ceres::EigenQuaternionManifold);
    ceres::Solver::Options options;
    options.max_num_iterations = 50;
    options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
    options.num_threads = 1;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (!summary.IsSolutionUsable() || !t.allFinite()) return pose;
    return Rigid3d(Eigen::Quaterniond(q[3], q[0], q[1], q[2]), t);
  }

  opengv::relative_pose::NoncentralRelativeAdapter make_adapter() const {
    return opengv::relative_pose::NoncentralRelativeAdapter(bearings1_, bearings2_, cameras1_,
                                                            cameras2_, offsets_, rotations_);
  }

  /// The epipolar model of every (camera in frame 1, camera in frame 2) pair.
  std::vector<EpipolarModel> pair_models(const Rigid3d& pose) const {
    const size_t n = faces_.num_cameras();
    std::vector<EpipolarModel> models(n * n);
    for (size_t a = 0; a < n; ++a)
      for (size_t b = 0; b < n; ++b)
        models[a * n + b] =
            camera_pair_model(pose, faces_, static_cast<int>(a), static_cast<int>(b));
    return models;
  }

  double truncated_cost(const std::vector<EpipolarModel>& pairs, size_t i) const {
    const size_t n = faces_.num_cameras();
    const EpipolarModel& model = pairs[static_cast<size_t>(cameras1_[i]) * n + cameras2_[i]];
    if (model.cam2_from_cam1.translation.squaredNorm() > 0.0)
      return metric_.truncated_cost(model, data_[i]);
    return rotation_only_cost(model.cam2_from_cam1.rotation, data_[i]);
  }

  /// Two coinciding centres: each bearing against the other one rotated onto its face, pixel
  /// distance over the level's sigma, squared; 2 chi2 for an outlier, as the metrics' cost.
  double rotation_only_cost(const Eigen::Quaterniond& cam2_from_cam1,
                            const BearingCorrespondence& c) const {
    const InlierThreshold& threshold = metric_.threshold();
    const auto direction = [&](const BearingMeasurement& m, const Eigen::Vector3d& predicted) {
      const VirtualPinhole& face = metric_.faces()[static_cast<size_t>(m.face)];
      Eigen::Vector2d a, b;
      if (!face.project(m.bearing, &a) || !face.project(predicted, &b))
        return std::numeric_limits<double>::infinity();
      const double sigma = threshold.sigma_at(m.level);
      return (a - b).squaredNorm() / (sigma * sigma);
    };
    const double e1 = direction(c.view1, cam2_from_cam1.conjugate() * c.view2.bearing);
    const double e2 = direction(c.view2, cam2_from_cam1 * c.view1.bearing);
    if (!(e1 <= threshold.chi2) || !(e2 <= threshold.chi2)) return 2.0 * threshold.chi2;
    return e1 + e2;
  }

  const std::vector<BearingCorrespondence>& data_;
  const RigFaceViews& faces_;
  const EpipolarInlierMetric& metric_;
  GeneralizedRelativePoseOptions options_;
  opengv::bearingVectors_t bearings1_, bearings2_;
  std::vector<int> cameras1_, cameras2_;
  opengv::translations_t offsets_;  ///< each camera's centre in the body
  opengv::rotations_t rotations_;   ///< body_from_cam
};

}  // namespace

void GeneralizedRelativePoseOptions::validate() const {
  ransac.validate();
  if (!rotation_prior.coeffs().allFinite() || std::abs(rotation_prior.norm() - 1.0) > 1e-6)
    throw std::invalid_argument("GeneralizedRelativePoseOptions: rotation_prior is not unit");
}

EpipolarModel camera_pair_model(const Rigid3d& body2_from_body1, const RigFaceViews& faces,
                                int camera1, int camera2) {
  const Rigid3d cam2_from_cam1 = faces.cam_from_body.at(static_cast<size_t>(camera2)) *
                                 body2_from_body1 *
                                 faces.cam_from_body.at(static_cast<size_t>(camera1)).inverse();
  if (cam2_from_cam1.translation.norm() <= kSameCentre)
    return EpipolarModel{Eigen::Matrix3d::Zero(), Rigid3d(cam2_from_cam1.rotation, {})};
  return epipolar_model_from_pose(cam2_from_cam1);
}

GeneralizedRelativePoseResult estimate_generalized_relative_pose(
    const std::vector<BearingCorrespondence>& correspondences, const RigFaceViews& faces,
    const EpipolarInlierMetric& metric, const GeneralizedRelativePoseOptions& options,
    size_t min_inliers) {
  options.validate();
  faces.validate();
  if (metric.faces().size() != faces.faces.size())
    throw std::invalid_argument("estimate_generalized_relative_pose: the metric's faces (" +
                                std::to_string(metric.faces().size()) + ") are not the rig's (" +
                                std::to_string(faces.faces.size()) + ")");
  GeneralizedRelativePoseResult result;
  result.inliers.assign(correspondences.size(), 0);
  const GeneralizedRelativePoseEstimator estimator(correspondences, faces, metric, options);
  if (correspondences.size() < estimator.sample_size()) return result;
  Rigid3d best;
  result.stats = ransac(estimator, options.ransac, &best);
  if (result.stats.iterations == 0 || !std::isfinite(result.stats.score)) return result;
  result.body2_from_body1 = best;
  result.inliers = estimator.inliers(best, &result.num_inliers);
  result.success = result.num_inliers >= std::max(min_inliers, estimator.sample_size());
  return result;
}

}  // namespace cubemap
