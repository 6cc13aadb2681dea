#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/epipolar.h"

namespace cubemap {

/// The inlier bound shared by all metrics: feature noise sigma (face pixels at pyramid level
/// 0, multiplied by level_scale_factor per level) and a chi-square bound with one degree of
/// freedom (3.84: 95 %). A measurement passes when its distance to the epipolar curve is
/// within threshold_px(level) = sqrt(chi2) * sigma(level), in the metric's own measure.
struct InlierThreshold {
  double sigma_px = 1.0;
  double level_scale_factor = 1.2;
  double chi2 = 3.84;

  double sigma_at(int level) const;
  double threshold_px(int level) const;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// Squared errors of one correspondence against a model, one per direction (view 1's
/// measurement against the epipolar plane from view 2, and the other way round), scaled so
/// that the measurement passes when its error is at most InlierThreshold::chi2.
struct EpipolarErrors {
  double view1 = 0.0;
  double view2 = 0.0;
  /// ORB-SLAM-style symmetric score of an inlier: sum over both directions of chi2 - error.
  double symmetric_score(double chi2) const { return (chi2 - view1) + (chi2 - view2); }
};

/// Decides whether a bearing correspondence fits an essential matrix. All metrics share this
/// interface so that RANSAC, triangulation and benchmarks take any of them.
class EpipolarInlierMetric {
 public:
  EpipolarInlierMetric(FaceViews faces, InlierThreshold threshold);
  virtual ~EpipolarInlierMetric() = default;

  virtual std::string_view name() const = 0;
  /// Errors of the correspondence against the model; never NaN (degenerate geometry gives
  /// +infinity, an outlier). Above chi2 a metric may return a lower bound of the exact error
  /// (it is an outlier either way).
  virtual EpipolarErrors errors(const EpipolarModel& model,
                                const BearingCorrespondence& correspondence) const = 0;

  /// MSAC cost truncated per correspondence: errors.view1 + errors.view2 for an inlier,
  /// 2 * chi2 otherwise. A metric may skip work once the first direction fails.
  virtual double truncated_cost(const EpipolarModel& model,
                                const BearingCorrespondence& correspondence) const;

  /// Inlier when both directions pass.
  bool is_inlier(const EpipolarModel& model, const BearingCorrespondence& correspondence) const {
    const EpipolarErrors e = errors(model, correspondence);
    return e.view1 <= threshold_.chi2 && e.view2 <= threshold_.chi2;
  }
  const InlierThreshold& threshold() const { return threshold_; }
  const FaceViews& faces() const { return faces_; }

 protected:
  /// The face a measurement refers to; throws std::out_of_range for a bad index.
  const VirtualPinhole& face_of(const BearingMeasurement& m) const {
    if (m.face < 0 || m.face >= static_cast<int>(faces_.size())) throw_bad_face(m.face);
    return faces_[m.face];
  }
  [[noreturn]] void throw_bad_face(int face) const;

  FaceViews faces_;
  InlierThreshold threshold_;
};

/// sin(theta) of the CubemapSLAM paper (section 2.3): the angle that a `threshold_px` offset
/// perpendicular to the epipolar line subtends at the measurement, computed on the face of
/// the measurement: tan(phi + theta) = (th + |PO'|) / |CO'|, tan(phi) = |PO'| / |CO'|, with
/// |OO'| = |e . OP| / |e|, e = n x z, |PO'| = sqrt(|OP|^2 - |OO'|^2), |CO'| = sqrt(f^2 + |OO'|^2).
/// `plane_normal` is the epipolar plane's normal in the measuring camera's frame.
double sin_theta_bound(const VirtualPinhole& face, const Eigen::Vector3d& bearing,
                       const Eigen::Vector3d& plane_normal, double threshold_px);

/// The paper's metric: |r^T n| / (|r| |n|) <= |sin(theta)|, in both directions.
class SinThetaMetric final : public EpipolarInlierMetric {
 public:
  SinThetaMetric(FaceViews faces, InlierThreshold threshold);
  std::string_view name() const override { return "sin-theta"; }
  EpipolarErrors errors(const EpipolarModel& model, const BearingCorrespondence& c) const override;
  double truncated_cost(const EpipolarModel& model, const BearingCorrespondence& c) const override;

 private:
  /// What the bound needs of a face and a level, computed once: th, th^2 and the largest
  /// sin^2(theta) (at the face centre).
  struct LevelBounds {
    double th = 0.0, th2 = 0.0, largest2 = 0.0;
  };
  static constexpr int kTabulatedLevels = 16;
  LevelBounds level_bounds(const VirtualPinhole& face, int level) const;
  /// sin_theta_bound's ratio in squares (one square root, no trigonometry).
  double direction_error(const BearingMeasurement& m, const Eigen::Vector3d& normal) const;
  std::vector<LevelBounds> bounds_;         ///< [face * kTabulatedLevels + level]
  std::vector<Eigen::Vector3d> face_axes_;  ///< each face's optical axis in the camera frame
};

/// A constant angle to the epipolar plane (stella_vslam uses 1 degree), both directions.
class ConstantAngleMetric final : public EpipolarInlierMetric {
 public:
  /// `angle` (radians) is the bound at level 0; it grows with the level's sigma.
  ConstantAngleMetric(FaceViews faces, InlierThreshold threshold, double angle);
  std::string_view name() const override { return "constant-angle"; }
  EpipolarErrors errors(const EpipolarModel& model, const BearingCorrespondence& c) const override;
  double angle() const { return angle_; }

 private:
  double angle_;
};

/// OpenGV's CentralRelativePoseSacProblem test: triangulate with the model's pose, then
/// 1 - cos of the angle between each bearing and the reprojected point, against the bound
/// 1 - cos(angle) at level 0.
class ReprojectionAngleMetric final : public EpipolarInlierMetric {
 public:
  ReprojectionAngleMetric(FaceViews faces, InlierThreshold threshold, double angle);
  std::string_view name() const override { return "reprojection-angle"; }
  EpipolarErrors errors(const EpipolarModel& model, const BearingCorrespondence& c) const override;

 private:
  double one_minus_cos_bound_;
};

/// The plain algebraic residual |r2^T E r1| (E of unit translation) against a fixed bound,
/// the same for both directions.
class AlgebraicMetric final : public EpipolarInlierMetric {
 public:
  AlgebraicMetric(FaceViews faces, InlierThreshold threshold, double bound);
  std::string_view name() const override { return "algebraic"; }
  EpipolarErrors errors(const EpipolarModel& model, const BearingCorrespondence& c) const override;

 private:
  double bound_;
};

/// The ground truth the others approximate: the pixel distance from the measurement to the
/// epipolar line on the measurement's face (exact where the line's closest part stays on the
/// face), over sigma of the level.
class FacePixelDistanceMetric final : public EpipolarInlierMetric {
 public:
  using EpipolarInlierMetric::EpipolarInlierMetric;
  std::string_view name() const override { return "pixel-distance"; }
  EpipolarErrors errors(const EpipolarModel& model, const BearingCorrespondence& c) const override;
};

/// Pixel distance from the measurement's face pixel to the line where the plane with normal
/// `plane_normal` (camera frame) meets the face; infinite when the plane is parallel to the
/// face or the bearing does not point into the face's half space.
double face_pixel_distance_to_plane(const VirtualPinhole& face, const Eigen::Vector3d& bearing,
                                    const Eigen::Vector3d& plane_normal);

enum class InlierMetricKind {
  kSinTheta,
  kConstantAngle,
  kReprojectionAngle,
  kAlgebraic,
  kPixelDistance,
};

std::string_view metric_name(InlierMetricKind kind);
std::optional<InlierMetricKind> metric_from_name(std::string_view name);

/// A metric with comparable defaults: the constant angle, the reprojection angle and the
/// algebraic bound equal what threshold_px(0) subtends at the centre of faces[0]
/// (atan(th / f)), i.e. the sin-theta bound at the face centre.
std::unique_ptr<EpipolarInlierMetric> make_inlier_metric(InlierMetricKind kind, FaceViews faces,
                                                         InlierThreshold threshold = {});

}  // namespace cubemap
