#include "eval_command.h"

#include <iostream>
#include <memory>

#include "cubemap_slam/eval/trajectory_evaluation.h"
#include "cubemap_slam/eval/trajectory_plot.h"
#include "cubemap_slam/io/atomic_file.h"
#include "image_files.h"

namespace cubemap_cli {
using namespace cubemap_slam;

namespace {

struct EvalOptions {
  std::string estimate, groundtruth, json, plot;
  std::string align_estimate, align_groundtruth;
  EvaluationOptions evaluation;
  bool se3 = false;
};

void run_eval(EvalOptions o) {
  o.evaluation.with_scale = !o.se3;
  const Trajectory estimate = read_tum_trajectory(o.estimate);
  const Trajectory groundtruth = read_tum_trajectory(o.groundtruth);
  if (o.align_estimate.empty() != o.align_groundtruth.empty())
    throw std::runtime_error("--align-est and --align-gt go together");
  if (!o.align_estimate.empty()) {
    EvaluationOptions reference = o.evaluation;
    try {
      o.evaluation.fixed_alignment =
          evaluate_trajectory(read_tum_trajectory(o.align_estimate),
                              read_tum_trajectory(o.align_groundtruth), reference)
              .alignment;
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(o.align_estimate + ": " + e.what());
    }
  }
  TrajectoryEvaluation ev;
  try {
    ev = evaluate_trajectory(estimate, groundtruth, o.evaluation);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(o.estimate + ": " + e.what());
  }
  std::cout << evaluation_to_table(ev);
  if (!o.json.empty()) write_file_atomically(o.json, evaluation_to_json(ev));
  if (!o.plot.empty()) write_image_atomically(o.plot, plot_trajectories(estimate, groundtruth, ev));
}

}  // namespace

void add_eval_command(CLI::App& app) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* cmd =
      app.add_subcommand("eval", "ATE and RPE of a trajectory against ground truth (TUM files)");
  cmd->add_option("--est", o->estimate, "Estimated trajectory (TUM: t tx ty tz qx qy qz qw)")
      ->required();
  cmd->add_option("--gt", o->groundtruth, "Ground-truth trajectory (TUM)")->required();
  cmd->add_option("--max-dt", o->evaluation.max_time_difference,
                  "Largest timestamp difference of an associated pair, s")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  cmd->add_flag("--se3", o->se3, "Align with a rigid transform (6-DoF) instead of Sim3 (7-DoF)");
  cmd->add_option("--rpe-distance", o->evaluation.rpe_distance,
                  "Ground-truth metres per relative-pose-error pair")
      ->check(CLI::Range(0.01, 1e6))
      ->capture_default_str();
  cmd->add_option("--align-est", o->align_estimate,
                  "Align with the alignment of this trajectory to --align-gt instead of fitting "
                  "one (a run localized in the map of the run that wrote this trajectory)");
  cmd->add_option("--align-gt", o->align_groundtruth, "Ground truth of --align-est (TUM)");
  cmd->add_option("--json", o->json, "Write the numbers as JSON here");
  cmd->add_option("--plot", o->plot, "Write a top-view plot (PNG) here");
  cmd->callback([o]() { run_eval(*o); });
}

}  // namespace cubemap_cli
