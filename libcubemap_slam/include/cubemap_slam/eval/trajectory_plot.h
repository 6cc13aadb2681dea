#pragma once

#include <opencv2/core.hpp>

#include "cubemap_slam/eval/trajectory_evaluation.h"

namespace cubemap_slam {

/// A top view (the two axes along which the ground truth spreads most) of the aligned
/// estimate over the ground truth, the estimate coloured by its error, with a colour bar
/// and the ATE in the title. BGR, width x height.
cv::Mat plot_trajectories(const Trajectory& estimate, const Trajectory& groundtruth,
                          const TrajectoryEvaluation& evaluation, int width = 900,
                          int height = 800);

}  // namespace cubemap_slam
