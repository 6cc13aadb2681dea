#include "cubemap/generalized_absolute_pose.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <opengv/absolute_pose/NoncentralAbsoluteAdapter.hpp>
#include <opengv/absolute_pose/methods.hpp>
#include <stdexcept>

namespace cubemap {
namespace {

/// OpenGV's [R | t] is world_from_body (R rotates the body into the world, t its origin).
bool body_from_opengv(const opengv::transformation_t& t, Rigid3d* body_from_world) {
  const Eigen::Matrix3d r = t.block<3, 3>(0, 0);
  if (!r.allFinite() || !t.col(3).allFinite()) return false;
  if ((r * r.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || r.determinant() < 0)
    return false;
  *body_from_world = Rigid3d(r, t.col(3)).inverse();
  return true;
}

class GeneralizedAbsolutePoseEstimator {
 public:
  using Model = Rigid3d;

  /// i -> squared pixel error of correspondence i under `pose`.
  auto squared_error(const Model& pose) const {
    return [this, &pose](size_t i) { return error(pose, i); };
  }

  GeneralizedAbsolutePoseEstimator(const std::vector<PointBearing>& data, const RigFaceViews& faces,
                                   const GeneralizedAbsolutePoseOptions& options)
      : data_(data), faces_(faces), options_(options) {
    for (const Rigid3d& cam_from_body : faces.cam_from_body) {
      const Rigid3d body_from_cam = cam_from_body.inverse();
      offsets_.push_back(body_from_cam.translation);
      rotations_.push_back(body_from_cam.rotation_matrix());
    }
    for (const PointBearing& d : data) {
      bearings_.push_back(d.measurement.bearing.normalized());
      cameras_.push_back(faces.camera(d.measurement.face));
      points_.push_back(d.point);
      const double sigma =
          options.sigma_px * std::pow(options.level_scale_factor, d.measurement.level);
      thresholds_.push_back(options.chi2 * sigma * sigma);
    }
  }

  size_t sample_size() const {
    return options_.solver == GeneralizedAbsolutePoseSolver::kGPnP ? 6 : 3;
  }
  size_t num_data() const { return data_.size(); }

  void generate_models(const std::vector<size_t>& sample, std::vector<Model>* models) const {
    const opengv::absolute_pose::NoncentralAbsoluteAdapter adapter = make_adapter();
    const std::vector<int> indices(sample.begin(), sample.end());
    opengv::transformations_t solutions;
    if (options_.solver == GeneralizedAbsolutePoseSolver::kGP3P)
      solutions = opengv::absolute_pose::gp3p(adapter, indices);
    else
      solutions.push_back(opengv::absolute_pose::gpnp(adapter, indices));
    for (const auto& s : solutions) {
      Rigid3d pose;
      if (!body_from_opengv(s, &pose)) continue;
      bool in_front = true;  // the sample ahead of its cameras, along its bearings
      for (size_t i : sample) in_front &= in_camera(pose, i).dot(bearings_[i]) > 0.0;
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
    opengv::absolute_pose::NoncentralAbsoluteAdapter adapter = make_adapter();
    const Rigid3d world_from_body = pose->inverse();
    adapter.sett(world_from_body.translation);
    adapter.setR(world_from_body.rotation_matrix());
    Rigid3d refined;
    if (body_from_opengv(opengv::absolute_pose::optimize_nonlinear(adapter, inliers), &refined))
      *pose = refined;
  }

  std::vector<char> inliers(const Model& pose, size_t* count) const {
    return inlier_flags(data_.size(), thresholds_, squared_error(pose), count);
  }

 private:
  opengv::absolute_pose::NoncentralAbsoluteAdapter make_adapter() const {
    return opengv::absolute_pose::NoncentralAbsoluteAdapter(bearings_, cameras_, points_, offsets_,
                                                            rotations_);
  }
  Eigen::Vector3d in_camera(const Rigid3d& body_from_world, size_t i) const {
    return faces_.cam_from_body[cameras_[i]] * (body_from_world * points_[i]);
  }
  double error(const Rigid3d& body_from_world, size_t i) const {
    return rig_face_reprojection_error_squared(body_from_world, points_[i], data_[i].measurement,
                                               faces_);
  }

  const std::vector<PointBearing>& data_;
  const RigFaceViews& faces_;
  GeneralizedAbsolutePoseOptions options_;
  opengv::bearingVectors_t bearings_;
  std::vector<int> cameras_;
  opengv::points_t points_;
  opengv::translations_t offsets_;  ///< each camera's centre in the body
  opengv::rotations_t rotations_;   ///< body_from_cam
  std::vector<double> thresholds_;
};

}  // namespace

void GeneralizedAbsolutePoseOptions::validate() const {
  ransac.validate();
  if (!(chi2 > 0.0) || !(sigma_px > 0.0) || !(level_scale_factor >= 1.0))
    throw std::invalid_argument(
        "GeneralizedAbsolutePoseOptions: chi2 and sigma_px > 0, scale factor >= 1");
}

GeneralizedAbsolutePoseResult estimate_generalized_absolute_pose(
    const std::vector<PointBearing>& data, const RigFaceViews& faces,
    const GeneralizedAbsolutePoseOptions& options, size_t min_inliers) {
  options.validate();
  faces.validate();
  GeneralizedAbsolutePoseResult result;
  result.inliers.assign(data.size(), 0);
  for (const PointBearing& d : data) faces.camera(d.measurement.face);  // bad faces throw here
  const GeneralizedAbsolutePoseEstimator estimator(data, faces, options);
  if (data.size() < estimator.sample_size()) return result;
  Rigid3d best;
  result.stats = ransac(estimator, options.ransac, &best);
  if (result.stats.iterations == 0 || !std::isfinite(result.stats.score)) return result;
  result.body_from_world = best;
  result.inliers = estimator.inliers(best, &result.num_inliers);
  result.success = result.num_inliers >= std::max(min_inliers, estimator.sample_size());
  return result;
}

bool rig_centre_covariance(const Rigid3d& body_from_world, const std::vector<PointBearing>& data,
                           const RigFaceViews& faces, double sigma_px, double level_scale_factor,
                           Eigen::Matrix3d* covariance) {
  const Rigid3d world_from_body = body_from_world.inverse();
  // Pixel of a point on its measured face for the pose moved by (rotation dtheta about the
  // body's axes, centre + dc).
  const auto pixel = [&](const PointBearing& d, const Eigen::Matrix<double, 6, 1>& delta,
                         Eigen::Vector2d* out) {
    const Eigen::Vector3d dtheta = delta.head<3>();
    const double angle = dtheta.norm();
    const Eigen::Quaterniond dq = angle > 0
                                      ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, dtheta / angle))
                                      : Eigen::Quaterniond::Identity();
    const Rigid3d moved(world_from_body.rotation * dq,
                        world_from_body.translation + delta.tail<3>());
    const int face = d.measurement.face;
    return faces.faces[static_cast<size_t>(face)].project(
        Eigen::Vector3d(faces.cam_from_body_of_face(face) * (moved.inverse() * d.point)), out);
  };
  Eigen::Matrix<double, 6, 6> information = Eigen::Matrix<double, 6, 6>::Zero();
  size_t used = 0;
  for (const PointBearing& d : data) {
    const int face = d.measurement.face;
    if (face < 0 || face >= static_cast<int>(faces.faces.size())) continue;
    const double depth = (faces.cam_from_body_of_face(face) * (body_from_world * d.point)).norm();
    const double steps[2] = {1e-6, 1e-6 * std::max(depth, 1e-3)};  // rotation, centre
    Eigen::Matrix<double, 2, 6> jacobian;
    bool ok = true;
    for (int k = 0; k < 6 && ok; ++k) {
      Eigen::Matrix<double, 6, 1> delta = Eigen::Matrix<double, 6, 1>::Zero();
      const double h = steps[k / 3];
      Eigen::Vector2d plus = Eigen::Vector2d::Zero(), minus = Eigen::Vector2d::Zero();
      delta[k] = h;
      ok = pixel(d, delta, &plus);
      delta[k] = -h;
      ok = ok && pixel(d, delta, &minus);
      jacobian.col(k) = (plus - minus) / (2 * h);
    }
    if (!ok || !jacobian.allFinite()) continue;
    const double sigma = sigma_px * std::pow(level_scale_factor, d.measurement.level);
    information += jacobian.transpose() * jacobian / (sigma * sigma);
    ++used;
  }
  if (used < 3) return false;
  // Marginal of the centre: the Schur complement of the rotation block.
  const Eigen::Matrix3d a = information.topLeftCorner<3, 3>();
  const Eigen::Matrix3d b = information.topRightCorner<3, 3>();
  const Eigen::Matrix3d c = information.bottomRightCorner<3, 3>();
  Eigen::FullPivLU<Eigen::Matrix3d> lu_a(a);
  if (!lu_a.isInvertible()) return false;
  const Eigen::Matrix3d centre_information = c - b.transpose() * lu_a.inverse() * b;
  Eigen::FullPivLU<Eigen::Matrix3d> lu_c(centre_information);
  if (!lu_c.isInvertible()) return false;
  *covariance = lu_c.inverse();
  return covariance->allFinite();
}

}  // namespace cubemap
