#include "cubemap/pose_recovery.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "cubemap/epipolar.h"

namespace cubemap {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

struct Hypothesis {
  Rigid3d pose;
  std::vector<Eigen::Vector3d> points;
  std::vector<char> good;
  std::vector<double> parallaxes_deg;
  size_t num_good = 0;
};

Hypothesis evaluate(const Rigid3d& pose, const std::vector<BearingCorrespondence>& data,
                    const std::vector<char>& use, const FaceViews& faces,
                    const PoseRecoveryOptions& options) {
  Hypothesis h;
  h.pose = pose;
  h.points.assign(data.size(), Eigen::Vector3d::Zero());
  h.good.assign(data.size(), 0);
  for (size_t i = 0; i < data.size(); ++i) {
    if (!use[i]) continue;
    const TwoViewTriangulation t = triangulate_two_view(pose, data[i], faces, options.method);
    h.points[i] = t.point;
    const double parallax_deg = t.parallax * kRadToDeg;
    const bool good = t.in_front() && t.point.allFinite() &&
                      t.reprojection_error1_px <= options.max_reprojection_px &&
                      t.reprojection_error2_px <= options.max_reprojection_px &&
                      parallax_deg >= options.min_point_parallax_deg;
    if (good) {
      h.good[i] = 1;
      ++h.num_good;
      h.parallaxes_deg.push_back(parallax_deg);
    }
  }
  return h;
}

// Largest angle between a good point's view-1 bearing and their mean direction.
double bearing_spread_deg(const std::vector<BearingCorrespondence>& data,
                          const std::vector<char>& good) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < data.size(); ++i) {
    if (good[i]) mean += data[i].view1.bearing.normalized();
  }
  if (mean.norm() == 0.0) return 180.0;
  double spread = 0.0;
  for (size_t i = 0; i < data.size(); ++i) {
    if (good[i]) spread = std::max(spread, angle_between(mean, data[i].view1.bearing));
  }
  return spread * kRadToDeg;
}

}  // namespace

void PoseRecoveryOptions::validate() const {
  if (min_parallax_deg < 0.0 || max_reprojection_px <= 0.0 || min_triangulated_ratio < 0.0 ||
      min_triangulated_ratio > 1.0 || ambiguity_ratio <= 0.0 || ambiguity_ratio > 1.0 ||
      min_point_parallax_deg < 0.0 || min_bearing_spread_deg < 0.0) {
    throw std::invalid_argument("PoseRecoveryOptions: a threshold is out of range");
  }
}

PoseRecoveryResult recover_pose(const Eigen::Matrix3d& essential,
                                const std::vector<BearingCorrespondence>& data,
                                const std::vector<char>& use, const FaceViews& faces,
                                const PoseRecoveryOptions& options) {
  options.validate();
  if (use.size() != data.size())
    throw std::invalid_argument("recover_pose: use has the wrong size");
  PoseRecoveryResult result;
  const size_t num_used = static_cast<size_t>(std::count(use.begin(), use.end(), 1));
  if (num_used < options.min_triangulated || num_used < 5 || !essential.allFinite()) {
    result.reason = "only " + std::to_string(num_used) + " correspondences to triangulate";
    return result;
  }
  std::vector<Hypothesis> hypotheses;
  for (const Rigid3d& pose : decompose_essential(essential)) {
    hypotheses.push_back(evaluate(pose, data, use, faces, options));
  }
  std::vector<size_t> order = {0, 1, 2, 3};
  std::sort(order.begin(), order.end(),
            [&](size_t a, size_t b) { return hypotheses[a].num_good > hypotheses[b].num_good; });
  for (size_t i = 0; i < 4; ++i) result.good_per_hypothesis[i] = hypotheses[i].num_good;
  Hypothesis& best = hypotheses[order[0]];
  const size_t second = hypotheses[order[1]].num_good;

  result.cam2_from_cam1 = best.pose;
  result.num_good = best.num_good;
  if (!best.parallaxes_deg.empty()) {
    auto mid = best.parallaxes_deg.begin() + best.parallaxes_deg.size() / 2;
    std::nth_element(best.parallaxes_deg.begin(), mid, best.parallaxes_deg.end());
    result.median_parallax_deg = *mid;
  }
  result.points = std::move(best.points);
  result.good = std::move(best.good);

  std::ostringstream why;
  const size_t needed =
      std::max(options.min_triangulated,
               static_cast<size_t>(std::ceil(options.min_triangulated_ratio * num_used)));
  if (result.num_good < needed) {
    why << "only " << result.num_good << " of " << num_used << " points triangulate well (need "
        << needed << ")";
    result.status = PoseRecoveryStatus::kTooFewTriangulated;
  } else if (second > options.ambiguity_ratio * result.num_good) {
    why << "ambiguous: two pose hypotheses triangulate " << result.num_good << " and " << second
        << " points";
    result.status = PoseRecoveryStatus::kAmbiguous;
  } else if (bearing_spread_deg(data, result.good) < options.min_bearing_spread_deg) {
    why << "degenerate: the points lie within " << bearing_spread_deg(data, result.good)
        << " deg of one direction";
    result.status = PoseRecoveryStatus::kDegenerate;
  } else if (result.median_parallax_deg < options.min_parallax_deg) {
    why << "low parallax: median " << result.median_parallax_deg << " deg (need "
        << options.min_parallax_deg << ")";
    result.status = PoseRecoveryStatus::kLowParallax;
  } else {
    result.status = PoseRecoveryStatus::kSuccess;
  }
  result.reason = why.str();
  return result;
}

}  // namespace cubemap
