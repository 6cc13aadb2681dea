#include "cubemap/similarity_estimation.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace cubemap {
namespace {

double face_error_squared(const Eigen::Vector3d& in_cam, const BearingMeasurement& m,
                          const FaceViews& faces) {
  if (m.face < 0 || m.face >= static_cast<int>(faces.size()))
    return std::numeric_limits<double>::infinity();
  const VirtualPinhole& view = faces[m.face];
  Eigen::Vector2d predicted, measured;
  if (!view.project(in_cam, &predicted) || !view.project(m.bearing, &measured))
    return std::numeric_limits<double>::infinity();
  return (predicted - measured).squaredNorm();
}

class SimilarityEstimator {
 public:
  using Model = Similarity3d;

  SimilarityEstimator(const std::vector<PointPair>& pairs, const FaceViews& faces1,
                      const FaceViews& faces2, const SimilarityOptions& options)
      : pairs_(pairs),
        faces1_(faces1),
        faces2_(faces2),
        max_depth_ratio_(options.max_depth_ratio),
        with_scale_(!options.fix_scale) {
    for (const PointPair& p : pairs) {
      const double s1 =
          options.sigma_px * std::pow(options.level_scale_factor, p.measurement1.level);
      const double s2 =
          options.sigma_px * std::pow(options.level_scale_factor, p.measurement2.level);
      thresholds_.emplace_back(options.chi2 * s1 * s1, options.chi2 * s2 * s2);
    }
  }

  size_t sample_size() const { return 3; }
  size_t num_data() const { return pairs_.size(); }

  void generate_models(const std::vector<size_t>& sample, std::vector<Model>* models) const {
    std::vector<Eigen::Vector3d> from, to;
    for (size_t i : sample) {
      from.push_back(pairs_[i].point1);
      to.push_back(pairs_[i].point2);
    }
    // Three points must span a triangle, not a line.
    const Eigen::Vector3d normal = (from[1] - from[0]).cross(from[2] - from[0]);
    if (!(normal.norm() > 1e-12 * (from[1] - from[0]).squaredNorm())) return;
    try {
      models->push_back(umeyama_alignment(from, to, with_scale_));
    } catch (const std::invalid_argument&) {
    }
  }

  bool inlier(const Model& s, size_t i, double* cost) const {
    const Eigen::Vector2d e = similarity_errors_squared(s, pairs_[i], faces1_, faces2_);
    const bool in = e[0] < thresholds_[i].first && e[1] < thresholds_[i].second &&
                    depths_agree(s, pairs_[i], max_depth_ratio_);
    if (cost) *cost = in ? 0.5 * (e[0] / thresholds_[i].first + e[1] / thresholds_[i].second) : 1.0;
    return in;
  }

  double score_model(const Model& s, double bail_out, size_t* num_inliers) const {
    double score = 0.0;
    *num_inliers = 0;
    for (size_t i = 0; i < pairs_.size(); ++i) {
      double cost = 1.0;
      *num_inliers += inlier(s, i, &cost);
      score += cost;
      if (score > bail_out) return score;
    }
    return score;
  }

  void refine_model(Model* s) const {
    std::vector<Eigen::Vector3d> from, to;
    for (size_t i = 0; i < pairs_.size(); ++i) {
      if (!inlier(*s, i, nullptr)) continue;
      from.push_back(pairs_[i].point1);
      to.push_back(pairs_[i].point2);
    }
    if (from.size() < 4) return;
    try {
      *s = umeyama_alignment(from, to, with_scale_);
    } catch (const std::invalid_argument&) {
    }
  }

 private:
  const std::vector<PointPair>& pairs_;
  const FaceViews& faces1_;
  const FaceViews& faces2_;
  double max_depth_ratio_;
  bool with_scale_;
  std::vector<std::pair<double, double>> thresholds_;
};

}  // namespace

void SimilarityOptions::validate() const {
  ransac.validate();
  if (!(chi2 > 0.0) || !(sigma_px > 0.0) || !(level_scale_factor >= 1.0))
    throw std::invalid_argument("SimilarityOptions: chi2 and sigma_px > 0, scale factor >= 1");
  if (!(max_depth_ratio > 1.0))
    throw std::invalid_argument("SimilarityOptions: max_depth_ratio > 1");
}

bool depths_agree(const Similarity3d& cam2_from_cam1, const PointPair& pair,
                  double max_depth_ratio) {
  const double carried = (cam2_from_cam1 * pair.point1).norm();
  const double own = pair.point2.norm();
  return carried < max_depth_ratio * own && own < max_depth_ratio * carried;
}

Eigen::Vector2d similarity_errors_squared(const Similarity3d& cam2_from_cam1, const PointPair& pair,
                                          const FaceViews& faces1, const FaceViews& faces2) {
  return {face_error_squared(cam2_from_cam1.inverse() * pair.point2, pair.measurement1, faces1),
          face_error_squared(cam2_from_cam1 * pair.point1, pair.measurement2, faces2)};
}

SimilarityResult estimate_similarity(const std::vector<PointPair>& pairs, const FaceViews& faces1,
                                     const FaceViews& faces2, const SimilarityOptions& options,
                                     size_t min_inliers) {
  options.validate();
  SimilarityResult result;
  result.inliers.assign(pairs.size(), 0);
  if (pairs.size() < 3) return result;
  const SimilarityEstimator estimator(pairs, faces1, faces2, options);
  Similarity3d best;
  result.stats = ransac(estimator, options.ransac, &best);
  if (result.stats.num_inliers < std::max<size_t>(min_inliers, 3)) return result;
  for (size_t i = 0; i < pairs.size(); ++i) {
    result.inliers[i] = estimator.inlier(best, i, nullptr);
    result.num_inliers += result.inliers[i];
  }
  result.cam2_from_cam1 = best;
  result.success = result.num_inliers >= std::max<size_t>(min_inliers, 3);
  return result;
}

}  // namespace cubemap
