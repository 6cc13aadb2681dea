#include "cubemap/absolute_pose_estimation.h"

#include "cubemap/generalized_absolute_pose.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opengv/absolute_pose/CentralAbsoluteAdapter.hpp>
#include <opengv/absolute_pose/methods.hpp>
#include <stdexcept>

namespace cubemap {
namespace {

/// OpenGV's [R | t] is world_from_cam (R rotates camera into world, t the camera centre).
Rigid3d cam_from_opengv(const opengv::transformation_t& t) {
  const Eigen::Matrix3d r = t.block<3, 3>(0, 0);
  if (!r.allFinite() || !t.col(3).allFinite()) return Rigid3d(Eigen::Quaterniond(0, 0, 0, 0), {});
  return Rigid3d(r, t.col(3)).inverse();
}

bool valid_pose(const Rigid3d& pose) {
  return pose.rotation.coeffs().allFinite() && pose.translation.allFinite() &&
         std::abs(pose.rotation.norm() - 1.0) < 1e-6;
}

class AbsolutePoseEstimator {
 public:
  using Model = Rigid3d;

  /// i -> squared pixel error of correspondence i under `pose`.
  auto squared_error(const Model& pose) const {
    return
        [this, &pose](size_t i) { return face_reprojection_error_squared(pose, data_[i], faces_); };
  }

  AbsolutePoseEstimator(const std::vector<PointBearing>& data, const FaceViews& faces,
                        const AbsolutePoseOptions& options)
      : data_(data), faces_(faces), options_(options) {
    for (const PointBearing& d : data) {
      bearings_.push_back(d.measurement.bearing.normalized());
      points_.push_back(d.point);
      const double sigma =
          options.sigma_px * std::pow(options.level_scale_factor, d.measurement.level);
      thresholds_.push_back(options.chi2 * sigma * sigma);
    }
  }

  size_t sample_size() const { return options_.solver == AbsolutePoseSolver::kEPnP ? 6 : 3; }
  size_t num_data() const { return data_.size(); }

  void generate_models(const std::vector<size_t>& sample, std::vector<Model>* models) const {
    opengv::absolute_pose::CentralAbsoluteAdapter adapter(bearings_, points_);
    const std::vector<int> indices(sample.begin(), sample.end());
    opengv::transformations_t solutions;
    switch (options_.solver) {
      case AbsolutePoseSolver::kP3PKneip:
        solutions = opengv::absolute_pose::p3p_kneip(adapter, indices);
        break;
      case AbsolutePoseSolver::kP3PGao:
        solutions = opengv::absolute_pose::p3p_gao(adapter, indices);
        break;
      case AbsolutePoseSolver::kEPnP:
        solutions.push_back(opengv::absolute_pose::epnp(adapter, indices));
        break;
    }
    for (const auto& s : solutions) {
      const Rigid3d pose = cam_from_opengv(s);
      if (!valid_pose(pose)) continue;
      // The sample must lie in front of the camera along its bearings.
      bool in_front = true;
      for (size_t i : sample) in_front &= (pose * points_[i]).dot(bearings_[i]) > 0.0;
      if (in_front) models->push_back(pose);
    }
  }

  double score_model(const Model& pose, double bail_out, size_t* num_inliers) const {
    return msac_score(data_.size(), thresholds_, squared_error(pose), bail_out, num_inliers);
  }

  void refine_model(Model* pose) const {
    if (!options_.refine) return;
    std::vector<int> inliers;
    const std::vector<char> flags = this->inliers(*pose, nullptr);
    for (size_t i = 0; i < flags.size(); ++i)
      if (flags[i]) inliers.push_back(static_cast<int>(i));
    if (inliers.size() < 6) return;
    opengv::absolute_pose::CentralAbsoluteAdapter adapter(bearings_, points_);
    const Rigid3d world_from_cam = pose->inverse();
    adapter.sett(world_from_cam.translation);
    adapter.setR(world_from_cam.rotation_matrix());
    const Rigid3d refined =
        cam_from_opengv(opengv::absolute_pose::optimize_nonlinear(adapter, inliers));
    if (valid_pose(refined)) *pose = refined;
  }

  std::vector<char> inliers(const Model& pose, size_t* count) const {
    return inlier_flags(data_.size(), thresholds_, squared_error(pose), count);
  }

 private:
  const std::vector<PointBearing>& data_;
  const FaceViews& faces_;
  AbsolutePoseOptions options_;
  opengv::bearingVectors_t bearings_;
  opengv::points_t points_;
  std::vector<double> thresholds_;
};

}  // namespace

void AbsolutePoseOptions::validate() const {
  ransac.validate();
  if (!(chi2 > 0.0) || !(sigma_px > 0.0) || !(level_scale_factor >= 1.0))
    throw std::invalid_argument("AbsolutePoseOptions: chi2 and sigma_px > 0, scale factor >= 1");
}

double face_reprojection_error_squared(const Rigid3d& cam_from_world, const PointBearing& data,
                                       const FaceViews& faces) {
  const int face = data.measurement.face;
  if (face < 0 || face >= static_cast<int>(faces.size()))
    return std::numeric_limits<double>::infinity();
  const VirtualPinhole& view = faces[face];
  Eigen::Vector2d predicted, measured;
  const Eigen::Vector3d in_cam = cam_from_world * data.point;
  if (!view.project(in_cam, &predicted) || !view.project(data.measurement.bearing, &measured))
    return std::numeric_limits<double>::infinity();
  return (predicted - measured).squaredNorm();
}

bool camera_centre_covariance(const Rigid3d& cam_from_world, const std::vector<PointBearing>& data,
                              const FaceViews& faces, double sigma_px, double level_scale_factor,
                              Eigen::Matrix3d* covariance) {
  return rig_centre_covariance(cam_from_world, data, RigFaceViews::repeated(faces, {Rigid3d()}),
                               sigma_px, level_scale_factor, covariance);
}

AbsolutePoseResult estimate_absolute_pose(const std::vector<PointBearing>& data,
                                          const FaceViews& faces,
                                          const AbsolutePoseOptions& options, size_t min_inliers) {
  options.validate();
  AbsolutePoseResult result;
  result.inliers.assign(data.size(), 0);
  const AbsolutePoseEstimator estimator(data, faces, options);
  if (data.size() < estimator.sample_size()) return result;
  Rigid3d best;
  result.stats = ransac(estimator, options.ransac, &best);
  if (result.stats.iterations == 0 || !std::isfinite(result.stats.score)) return result;
  result.cam_from_world = best;
  result.inliers = estimator.inliers(best, &result.num_inliers);
  result.success = result.num_inliers >= std::max(min_inliers, estimator.sample_size());
  return result;
}

}  // namespace cubemap
