#include "cubemap_slam/eval/trajectory_evaluation.h"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace cubemap_slam {

std::vector<std::pair<size_t, size_t>> associate_by_time(const Trajectory& estimate,
                                                         const Trajectory& groundtruth,
                                                         double max_difference) {
  struct Candidate {
    double difference;
    size_t est, gt;
  };
  std::vector<Candidate> candidates;
  for (size_t i = 0; i < estimate.size(); ++i) {
    const double t = estimate[i].timestamp;
    auto it = std::lower_bound(groundtruth.begin(), groundtruth.end(), t,
                               [](const StampedPose& p, double x) { return p.timestamp < x; });
    for (auto j : {it, it == groundtruth.begin() ? it : it - 1}) {
      if (j == groundtruth.end()) continue;
      const double d = std::abs(j->timestamp - t);
      if (d <= max_difference) {
        candidates.push_back({d, i, static_cast<size_t>(j - groundtruth.begin())});
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    return a.difference < b.difference || (a.difference == b.difference && a.est < b.est);
  });
  std::vector<char> used_est(estimate.size(), 0), used_gt(groundtruth.size(), 0);
  std::vector<std::pair<size_t, size_t>> matches;
  for (const Candidate& c : candidates) {
    if (used_est[c.est] || used_gt[c.gt]) continue;
    used_est[c.est] = used_gt[c.gt] = 1;
    matches.emplace_back(c.est, c.gt);
  }
  std::sort(matches.begin(), matches.end());
  return matches;
}

void EvaluationOptions::validate() const {
  if (!(max_time_difference >= 0.0)) {
    throw std::invalid_argument("the maximum time difference must not be negative");
  }
  if (!(rpe_distance > 0.0)) throw std::invalid_argument("the RPE distance must be positive");
}

TrajectoryEvaluation evaluate_trajectory(const Trajectory& estimate, const Trajectory& groundtruth,
                                         const EvaluationOptions& options) {
  options.validate();
  TrajectoryEvaluation ev;
  ev.estimate_poses = estimate.size();
  ev.groundtruth_poses = groundtruth.size();
  ev.matches = associate_by_time(estimate, groundtruth, options.max_time_difference);
  ev.matched = ev.matches.size();
  if (ev.matched < 3) {
    throw std::invalid_argument("only " + std::to_string(ev.matched) + " of " +
                                std::to_string(estimate.size()) +
                                " estimated poses have a ground-truth pose within " +
                                std::to_string(options.max_time_difference) + " s (need 3)");
  }
  std::vector<Eigen::Vector3d> from, to;
  for (const auto& [e, g] : ev.matches) {
    from.push_back(estimate[e].world_from_cam.translation);
    to.push_back(groundtruth[g].world_from_cam.translation);
  }
  ev.alignment = options.fixed_alignment ? *options.fixed_alignment
                                         : umeyama_alignment(from, to, options.with_scale);
  const double fitted_scale =
      options.with_scale ? ev.alignment.scale : umeyama_alignment(from, to, true).scale;
  ev.scale_error_percent = fitted_scale > 0 ? 100.0 * (1.0 / fitted_scale - 1.0) : 0.0;
  double sum_squared = 0.0;
  for (size_t k = 0; k < from.size(); ++k) {
    const double error = (to[k] - ev.alignment * from[k]).norm();
    ev.errors.push_back(error);
    sum_squared += error * error;
    ev.ate_mean += error;
    ev.ate_max = std::max(ev.ate_max, error);
  }
  ev.ate_rmse = std::sqrt(sum_squared / from.size());
  ev.ate_mean /= from.size();
  std::vector<double> sorted = ev.errors;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  ev.ate_median = sorted[sorted.size() / 2];

  // Ground-truth distance travelled along the matched poses.
  std::vector<double> distance(to.size(), 0.0);
  for (size_t k = 1; k < to.size(); ++k) distance[k] = distance[k - 1] + (to[k] - to[k - 1]).norm();
  ev.path_length = distance.back();
  ev.ate_rmse_percent_of_path = ev.path_length > 0 ? 100.0 * ev.ate_rmse / ev.path_length : 0.0;

  // Relative pose error over spans of rpe_distance metres of ground truth, estimate scaled
  // and rotated by the alignment.
  double sum_translation = 0.0, sum_rotation = 0.0;
  size_t j = 0;
  for (size_t i = 0; i < to.size(); ++i) {
    j = std::max(j, i + 1);
    while (j < to.size() && distance[j] - distance[i] < options.rpe_distance) ++j;
    if (j >= to.size()) break;
    const double travelled = distance[j] - distance[i];
    const auto& gi = groundtruth[ev.matches[i].second].world_from_cam;
    const auto& gj = groundtruth[ev.matches[j].second].world_from_cam;
    const auto& ei = estimate[ev.matches[i].first].world_from_cam;
    const auto& ej = estimate[ev.matches[j].first].world_from_cam;
    const cubemap::Rigid3d gt_rel = gi.inverse() * gj;
    cubemap::Rigid3d est_rel = ei.inverse() * ej;
    est_rel.translation *= ev.alignment.scale;
    sum_translation += (gt_rel.translation - est_rel.translation).norm() / travelled;
    sum_rotation += cubemap::rotation_angle_between(gt_rel.rotation, est_rel.rotation) * 180.0 /
                    M_PI / travelled;
    ++ev.rpe_pairs;
  }
  if (ev.rpe_pairs > 0) {
    ev.rpe_translation_percent = 100.0 * sum_translation / ev.rpe_pairs;
    ev.rpe_rotation_deg_per_m = sum_rotation / ev.rpe_pairs;
  }
  return ev;
}

std::string evaluation_to_json(const TrajectoryEvaluation& ev) {
  nlohmann::json j;
  j["poses"] = {{"estimate", ev.estimate_poses},
                {"groundtruth", ev.groundtruth_poses},
                {"matched", ev.matched}};
  j["ate_m"] = {
      {"rmse", ev.ate_rmse}, {"mean", ev.ate_mean}, {"median", ev.ate_median}, {"max", ev.ate_max}};
  j["path_length_m"] = ev.path_length;
  j["ate_rmse_percent_of_path"] = ev.ate_rmse_percent_of_path;
  j["scale_error_percent"] = ev.scale_error_percent;
  j["rpe"] = {{"pairs", ev.rpe_pairs},
              {"translation_percent", ev.rpe_translation_percent},
              {"rotation_deg_per_m", ev.rpe_rotation_deg_per_m}};
  const Eigen::Quaterniond q(ev.alignment.rotation);
  j["alignment"] = {
      {"scale", ev.alignment.scale},
      {"rotation_xyzw", {q.x(), q.y(), q.z(), q.w()}},
      {"translation",
       {ev.alignment.translation.x(), ev.alignment.translation.y(), ev.alignment.translation.z()}}};
  return j.dump(2) + "\n";
}

std::string evaluation_to_table(const TrajectoryEvaluation& ev) {
  std::ostringstream out;
  out.precision(4);
  out << "matched poses      " << ev.matched << " of " << ev.estimate_poses << " estimated, "
      << ev.groundtruth_poses << " ground truth\n"
      << "ATE RMSE           " << ev.ate_rmse << " m (" << ev.ate_rmse_percent_of_path << " % of "
      << ev.path_length << " m path)\n"
      << "ATE mean/median/max " << ev.ate_mean << " / " << ev.ate_median << " / " << ev.ate_max
      << " m\n"
      << "scale              " << ev.alignment.scale << " (alignment); the estimate "
      << (ev.scale_error_percent >= 0 ? "+" : "") << ev.scale_error_percent
      << " % against the truth\n"
      << "RPE per metre      " << ev.rpe_translation_percent << " %, " << ev.rpe_rotation_deg_per_m
      << " deg/m (" << ev.rpe_pairs << " pairs)\n";
  return out.str();
}

}  // namespace cubemap_slam
