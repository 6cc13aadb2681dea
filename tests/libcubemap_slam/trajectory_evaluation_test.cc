#include "cubemap_slam/eval/trajectory_evaluation.h"

#include <gtest/gtest.h>

#include <fstream>
#include <random>

#include "cubemap/file_format_error.h"
#include "cubemap_slam/eval/trajectory_plot.h"

namespace cubemap_slam {
namespace {

Trajectory helix(int n, double dt = 0.1) {
  Trajectory t;
  for (int i = 0; i < n; ++i) {
    const double s = 0.05 * i;
    const Eigen::Quaterniond q(Eigen::AngleAxisd(s, Eigen::Vector3d(0.2, 0.3, 1).normalized()));
    t.push_back(
        {i * dt, cubemap::Rigid3d(q, Eigen::Vector3d(3 * std::cos(s), 2 * std::sin(s), 0.2 * s))});
  }
  return t;
}

// est = known Sim3^-1 applied to the ground truth, plus noise: alignment gives the Sim3 back
// and the ATE equals the noise.
TEST(TrajectoryEvaluation, RecoversAKnownSim3AndTheNoiseRmse) {
  const Trajectory gt = helix(400);
  const double scale = 0.37;
  const Eigen::Matrix3d r =
      Eigen::AngleAxisd(1.1, Eigen::Vector3d(1, -2, 0.5).normalized()).toRotationMatrix();
  const Eigen::Vector3d t(4, -1, 2);
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.01);
  Trajectory est;
  double noise_sq = 0.0;
  for (const StampedPose& p : gt) {
    const Eigen::Vector3d n(noise(rng), noise(rng), noise(rng));
    noise_sq += n.squaredNorm();
    // gt = scale * R * est + t  =>  est = R^T (gt + n - t) / scale
    const Eigen::Vector3d position = r.transpose() * (p.world_from_cam.translation + n - t) / scale;
    est.push_back({p.timestamp + 0.002,
                   cubemap::Rigid3d(Eigen::Quaterniond(r.transpose()) * p.world_from_cam.rotation,
                                    position)});
  }
  const TrajectoryEvaluation ev = evaluate_trajectory(est, gt);
  EXPECT_EQ(ev.matched, 400u);
  EXPECT_NEAR(ev.alignment.scale, scale, 1e-3);
  EXPECT_LT((ev.alignment.rotation_matrix() - r).norm(), 1e-3);
  EXPECT_LT((ev.alignment.translation - t).norm(), 5e-3);
  EXPECT_NEAR(ev.ate_rmse, std::sqrt(noise_sq / gt.size()), 1e-3);
  EXPECT_GT(ev.path_length, 15.0);
  EXPECT_NEAR(ev.ate_rmse_percent_of_path, 100 * ev.ate_rmse / ev.path_length, 1e-9);
  EXPECT_GT(ev.rpe_pairs, 100u);
  EXPECT_LT(ev.rpe_translation_percent, 5.0);
  // Without scale the same data cannot be aligned.
  EvaluationOptions se3;
  se3.with_scale = false;
  EXPECT_GT(evaluate_trajectory(est, gt, se3).ate_rmse, 0.5);
  // Plot and JSON are produced.
  const cv::Mat plot = plot_trajectories(est, gt, ev);
  EXPECT_EQ(plot.cols, 900);
  EXPECT_NE(evaluation_to_json(ev).find("\"rmse\""), std::string::npos);
}

TEST(TrajectoryEvaluation, SE3AlignmentOfARigidCopyIsExact) {
  const Trajectory gt = helix(100);
  Trajectory est = gt;
  const cubemap::Rigid3d offset(
      Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ())),
      Eigen::Vector3d(1, 2, 3));
  for (StampedPose& p : est) p.world_from_cam = offset * p.world_from_cam;
  EvaluationOptions se3;
  se3.with_scale = false;
  const TrajectoryEvaluation ev = evaluate_trajectory(est, gt, se3);
  EXPECT_LT(ev.ate_rmse, 1e-9);
  EXPECT_DOUBLE_EQ(ev.alignment.scale, 1.0);
  EXPECT_LT(ev.rpe_translation_percent, 1e-6);
}

TEST(TrajectoryEvaluation, ScaleErrorOfAnEstimateTooLarge) {
  // An estimate 10 % too large (a rig whose scale is off), in its own frame.
  const Trajectory gt = helix(100);
  Trajectory est = gt;
  const cubemap::Rigid3d offset(
      Eigen::Quaterniond(Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitX())),
      Eigen::Vector3d(-2, 0.5, 1));
  for (StampedPose& p : est) {
    p.world_from_cam = offset * p.world_from_cam;
    p.world_from_cam.translation *= 1.1;
  }
  EvaluationOptions se3;
  se3.with_scale = false;
  const TrajectoryEvaluation metric = evaluate_trajectory(est, gt, se3);
  EXPECT_NEAR(metric.scale_error_percent, 10.0, 1e-9);
  EXPECT_GT(metric.ate_rmse, 0.05);  // no scale in the alignment: the error shows
  const TrajectoryEvaluation sim3 = evaluate_trajectory(est, gt);
  EXPECT_NEAR(sim3.scale_error_percent, 10.0, 1e-9);
  EXPECT_LT(sim3.ate_rmse, 1e-9);
  EXPECT_NE(evaluation_to_json(sim3).find("\"scale_error_percent\": "), std::string::npos);
  // The exact copy: no scale error.
  EXPECT_NEAR(evaluate_trajectory(gt, gt, se3).scale_error_percent, 0.0, 1e-9);
}

TEST(TrajectoryEvaluation, AssociatesNearestTimestampsOnce) {
  Trajectory gt = helix(10, 1.0), est = helix(10, 1.0);
  for (StampedPose& p : est) p.timestamp += 0.3;
  EXPECT_TRUE(associate_by_time(est, gt, 0.2).empty());
  EXPECT_EQ(associate_by_time(est, gt, 0.35).size(), 10u);
  // Mismatched timestamps: a clear error.
  try {
    EvaluationOptions options;
    evaluate_trajectory(est, gt, options);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("only 0 of 10 estimated poses"), std::string::npos)
        << e.what();
  }
}

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + "/" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(TumTrajectory, ReadsWritesAndRejectsBadFiles) {
  const Trajectory gt = helix(20);
  const std::string path = ::testing::TempDir() + "/traj.txt";
  write_tum_trajectory(path, gt);
  const Trajectory back = read_tum_trajectory(path);
  ASSERT_EQ(back.size(), gt.size());
  EXPECT_LT((back[7].world_from_cam.translation - gt[7].world_from_cam.translation).norm(), 1e-8);
  auto error = [](const std::string& file) {
    try {
      read_tum_trajectory(file);
    } catch (const cubemap::FileFormatError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string empty = write_temp("empty.txt", "# nothing\n");
  EXPECT_EQ(error(empty), empty + ": no poses in the file");
  const std::string short_line = write_temp("short.txt", "0 1 2 3 0 0 0 1\n1 1 2 3 0 0\n");
  EXPECT_EQ(error(short_line), short_line + ":2: expected 8 numbers 't tx ty tz qx qy qz qw'");
  const std::string word = write_temp("word.txt", "0 1 2 x 0 0 0 1\n");
  EXPECT_EQ(error(word), word + ":1: 'x' is not a number");
  const std::string backwards = write_temp("back.txt", "1 0 0 0 0 0 0 1\n0.5 0 0 0 0 0 0 1\n");
  EXPECT_EQ(error(backwards), backwards + ":2: timestamps must increase");
  const std::string zero_q = write_temp("zeroq.txt", "1 0 0 0 0 0 0 0\n");
  EXPECT_EQ(error(zero_q), zero_q + ":1: zero quaternion");
  EXPECT_EQ(error("/nonexistent/t.txt"), "/nonexistent/t.txt: cannot open the trajectory file");
}

TEST(Umeyama, NeedsThreeSpreadPoints) {
  EXPECT_THROW(umeyama_alignment({Eigen::Vector3d::Zero()}, {Eigen::Vector3d::Zero()}, true),
               std::invalid_argument);
  const std::vector<Eigen::Vector3d> same(5, Eigen::Vector3d(1, 1, 1));
  EXPECT_THROW(umeyama_alignment(same, same, true), std::invalid_argument);
}

}  // namespace
}  // namespace cubemap_slam
