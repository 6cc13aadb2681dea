#pragma once

#include <string>
#include <vector>

#include "cubemap/camera_models/camera_model.h"
#include "cubemap/inlier_metrics.h"
#include "cubemap_slam/features/orb_extractor.h"
#include "cubemap_slam/init/rig_initializer.h"
#include "cubemap_slam/init/two_view_initializer.h"
#include "cubemap_slam/optim/residual_metric.h"

namespace cubemap_slam {

enum class RigKind { kCube, kRectified };

/// The LoopClosing.* keys (defaults are ORB-SLAM's).
struct LoopClosingSettings {
  bool enabled = true;             ///< LoopClosing.enabled
  int min_consistency = 3;         ///< LoopClosing.minConsistency
  double min_shared_words = 0.8;   ///< LoopClosing.minSharedWordRatio
  int keyframes_after_loop = 10;   ///< LoopClosing.keyframesAfterLoop
  int min_word_matches = 20;       ///< LoopClosing.minWordMatches
  int min_sim3_inliers = 20;       ///< LoopClosing.minSim3Inliers
  int min_inliers = 40;            ///< LoopClosing.minInliers
  double max_correction = 0.05;    ///< LoopClosing.maxCorrectionRatio
  double min_inlier_share = 0.3;   ///< LoopClosing.minInlierShare
  int verify_keyframes = 3;        ///< LoopClosing.verifyKeyframes
  bool rigid_when_metric = false;  ///< LoopClosing.rigidWhenMetric
  int min_verify_matches = 30;     ///< LoopClosing.minVerifyMatches
  int min_essential_weight = 100;  ///< LoopClosing.essentialMinWeight
  bool global_ba = true;           ///< LoopClosing.globalBA
  int global_ba_iterations = 30;   ///< LoopClosing.globalBAIterations
};

/// Everything a run can be configured with; docs/settings.md describes every key.
struct Settings {
  std::string camera_file;        ///< Camera.file: empty = the dataset's calib_results.txt
  double camera_fov_degrees = 0;  ///< Camera.fov: 0 = from the camera file
  int face_size = 0;              ///< Cube.faceSize: 0 = from the lens (face_size_for_camera)
  int face_margin = 32;           ///< Cube.faceMargin
  RigKind rig = RigKind::kCube;   ///< Rig.type: cube | rect100
  double rect_fov_degrees = 100;  ///< Rig.rectFov
  OrbOptions orb;
  ResidualMetric metric = ResidualMetric::kReprojection;  ///< Optimization.metric
  bool final_ba = true;                                   ///< Optimization.finalBA
  int final_ba_iterations = 20;                           ///< Optimization.finalBAIterations
  cubemap::InlierMetricKind inlier_metric = cubemap::InlierMetricKind::kSinTheta;
  InitializerOptions initializer;
  /// CameraRig.initMinPoints, CameraRig.initMinParallaxDeg: a camera rig's own initialization.
  RigInitializerOptions rig_initializer;
  /// CameraRig.partnerTrackingBelow: TrackingOptions::partner_tracking_below.
  int partner_tracking_below = 150;
  LoopClosingSettings loop_closing;
  bool atlas = true;       ///< Atlas.enabled
  bool merge_maps = true;  ///< Atlas.mergeMaps
};

/// Reads a settings file ("%YAML:1.0", "Key.name: value" lines). Unknown keys and bad values
/// throw cubemap::FileFormatError naming the key and its line.
Settings read_settings(const std::string& path);
Settings parse_settings(const std::string& text, const std::string& name);

/// Every key with its default and meaning, as written in docs/settings.md.
std::vector<std::pair<std::string, std::string>> settings_reference();

/// The rig the settings ask for: cube faces of Cube.faceSize (or the lens' size) with
/// Cube.faceMargin, or the rectified view of Rig.rectFov with the same focal length.
Rig make_rig(const Settings& settings, const cubemap::CameraModel& camera);

/// A face size matching the lens' angular resolution near its axis (W / 2 px per radian at a
/// face's centre), rounded to a multiple of 2: no oversampling of the fisheye's pixels.
int face_size_for_camera(const cubemap::CameraModel& camera);

}  // namespace cubemap_slam
