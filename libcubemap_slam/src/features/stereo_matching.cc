#include "cubemap_slam/features/stereo_matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cubemap/essential_estimation.h"
#include "cubemap/triangulation.h"

namespace cubemap_slam {
namespace {

constexpr double kDegToRad = M_PI / 180.0;

/// A cheap first cut before the exact sin-theta test: no face bound reaches this angle to the
/// epipolar plane (level 7 of a 256-px face: about 3 degrees).
constexpr double kCoarseSine = 0.1;

struct Candidate {
  int distance = std::numeric_limits<int>::max();
  int second = std::numeric_limits<int>::max();
  size_t index = 0;
};

}  // namespace

void StereoMatchOptions::validate() const {
  epipolar.validate();
  if (max_descriptor_distance < 0 || max_descriptor_distance > 256 || !(ratio > 0.0) ||
      ratio > 1.0 || max_level_difference < 0 || !(reprojection_chi2 > 0.0) ||
      !(min_parallax_degrees >= 0.0))
    throw std::invalid_argument(
        "StereoMatchOptions: distance in [0, 256], ratio in (0, 1], level difference >= 0, "
        "reprojection chi2 > 0, parallax >= 0");
}

std::vector<StereoMatch> match_stereo(const FrameFeatures& features0,
                                      const cubemap::FaceViews& faces0,
                                      const FrameFeatures& features1,
                                      const cubemap::FaceViews& faces1,
                                      const cubemap::Rigid3d& cam1_from_cam0,
                                      const StereoMatchOptions& options) {
  options.validate();
  if (!(cam1_from_cam0.translation.norm() > 0.0))
    throw std::invalid_argument("match_stereo: the two cameras share their centre");
  // Both cameras' faces in one list: camera 1's measurements go at an offset.
  cubemap::FaceViews faces = faces0;
  faces.insert(faces.end(), faces1.begin(), faces1.end());
  const int offset = static_cast<int>(faces0.size());
  const cubemap::SinThetaMetric metric(faces, options.epipolar);
  const cubemap::EpipolarModel model = cubemap::epipolar_model_from_pose(cam1_from_cam0);
  const auto correspondence = [&](size_t i0, size_t i1) {
    cubemap::BearingCorrespondence c{features0.keypoints()[i0].measurement(),
                                     features1.keypoints()[i1].measurement()};
    c.view2.face += offset;
    return c;
  };

  // Forward: camera 0's best candidate in camera 1; backward: camera 1's best in camera 0.
  std::vector<Candidate> forward(features0.size()), backward(features1.size());
  const Eigen::Matrix3d& e = model.essential;
  for (size_t i0 = 0; i0 < features0.size(); ++i0) {
    const FaceKeypoint& k0 = features0.keypoints()[i0];
    const Eigen::Vector3d normal = e * k0.bearing;  // epipolar plane in camera 1
    const double normal_norm = normal.norm();
    if (!(normal_norm > 0.0)) continue;
    for (size_t i1 = 0; i1 < features1.size(); ++i1) {
      const FaceKeypoint& k1 = features1.keypoints()[i1];
      if (std::abs(k1.level - k0.level) > options.max_level_difference) continue;
      if (std::abs(k1.bearing.dot(normal)) > kCoarseSine * normal_norm) continue;
      const int distance = hamming_distance(features0.descriptor(i0), features1.descriptor(i1));
      if (distance > options.max_descriptor_distance) continue;
      if (distance >= forward[i0].second && distance >= backward[i1].second) continue;
      if (!metric.is_inlier(model, correspondence(i0, i1))) continue;
      for (auto [best, index] : {std::pair{&forward[i0], i1}, std::pair{&backward[i1], i0}}) {
        if (distance < best->distance) {
          best->second = best->distance;
          best->distance = distance;
          best->index = index;
        } else if (distance < best->second) {
          best->second = distance;
        }
      }
    }
  }

  std::vector<StereoMatch> matches;
  const double min_parallax = options.min_parallax_degrees * kDegToRad;
  for (size_t i0 = 0; i0 < features0.size(); ++i0) {
    const Candidate& f = forward[i0];
    if (f.distance > options.max_descriptor_distance) continue;
    if (f.second != std::numeric_limits<int>::max() && f.distance >= options.ratio * f.second)
      continue;
    if (backward[f.index].index != i0 || backward[f.index].distance != f.distance) continue;
    const cubemap::BearingCorrespondence c = correspondence(i0, f.index);
    const cubemap::TwoViewTriangulation t = cubemap::triangulate_two_view(cam1_from_cam0, c, faces);
    if (!t.in_front() || t.parallax < min_parallax || !t.point.allFinite()) continue;
    const double bound0 =
        std::sqrt(options.reprojection_chi2) * options.epipolar.sigma_at(c.view1.level);
    const double bound1 =
        std::sqrt(options.reprojection_chi2) * options.epipolar.sigma_at(c.view2.level);
    if (!(t.reprojection_error1_px <= bound0) || !(t.reprojection_error2_px <= bound1)) continue;
    matches.push_back({i0, f.index, t.point, t.parallax});
  }
  return matches;
}

}  // namespace cubemap_slam
