#pragma once

#include <string>
#include <vector>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/epipolar.h"
#include "cubemap/inlier_metrics.h"
#include "cubemap/ransac.h"

namespace cubemap {

/// OpenGV's minimal and linear solvers for the essential matrix.
enum class EssentialSolver {
  kNister5pt,     ///< Nister's five-point (OpenGV fivept_nister)
  kStewenius5pt,  ///< Stewenius' five-point (OpenGV fivept_stewenius, real parts)
  kEightPoint,    ///< the linear eight-point method (OpenGV eightpt)
};

struct EssentialRansacOptions {
  RansacOptions ransac;
  EssentialSolver solver = EssentialSolver::kNister5pt;
  bool refine = true;  ///< non-linear refinement of (R, t) on the inliers
  int refine_max_iterations = 50;

  void validate() const;
};

/// The result of estimate_essential. `model.essential` has unit-norm translation
/// (singular values 1, 1, 0); `model.cam2_from_cam1` is the decomposition the sample's
/// cheirality chose (use recover_pose for the one the data support).
struct EssentialResult {
  bool success = false;
  EpipolarModel model;
  std::vector<char> inliers;  ///< per correspondence, by the metric
  RansacStats stats;
};

/// Essential-matrix RANSAC on bearing correspondences (any mix of faces) with `metric` as the
/// inlier test and MSAC scoring, then refinement on the inliers. Fewer correspondences than
/// the solver's sample size give success = false, never a crash.
EssentialResult estimate_essential(const std::vector<BearingCorrespondence>& correspondences,
                                   const EpipolarInlierMetric& metric,
                                   const EssentialRansacOptions& options = {});

/// Refines (R, t) (|t| = 1) by minimising the robust (Huber) sum of the angles of both
/// bearings to their epipolar planes, scaled to face pixels over sigma, on the correspondences
/// marked in `use`.
EpipolarModel refine_relative_pose(const EpipolarModel& model,
                                   const std::vector<BearingCorrespondence>& correspondences,
                                   const std::vector<char>& use, const EpipolarInlierMetric& metric,
                                   int max_iterations = 50);

/// The model of (R, t): E = [t]x R with t normalised.
EpipolarModel epipolar_model_from_pose(const Rigid3d& cam2_from_cam1);

}  // namespace cubemap
