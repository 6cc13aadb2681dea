#pragma once

#include <cstdint>
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "cubemap/camera_models/camera_model.h"
#include "cubemap_slam/synth/scene.h"

namespace cubemap_slam::synth {

struct RenderOptions {
  int supersampling = 2;        ///< n x n rays per pixel
  double vignetting = 0.3;      ///< relative brightness lost at the edge of the field of view
  double noise_sigma = 1.5;     ///< Gaussian sensor noise, gray levels
  /// Poses averaged over the exposure (1: no blur); each pixel casts max(this, n x n) rays,
  /// ray k at pose k % samples and sub-pixel sample k % (n x n).
  int motion_blur_samples = 1;
  double exposure_s = 0.015;    ///< exposure time spanned by the blur samples
  /// Rolling shutter: the time from the top row's exposure to the bottom row's (0: a global
  /// shutter). Row v is exposed at time + rolling_shutter_s * (v / (rows - 1) - 0.5), so the
  /// frame's time is its middle row's.
  double rolling_shutter_s = 0.0;
  void validate() const;
};

/// Renders 8-bit gray fisheye frames through an OCamCalib model: each pixel's rays (the
/// model's bearings, supersampled), moved by the camera pose, hit the nearest textured quad;
/// textures are mip-filtered to the ray footprint. Pixels outside the field of view are 0.
/// Rows are rendered in parallel; the result depends only on the inputs and the seed.
class FisheyeRenderer {
 public:
  FisheyeRenderer(const cubemap::CameraModel& camera, const RenderOptions& options = {});

  /// The frame exposed around `time`; `exposure_gain` scales brightness (auto exposure).
  cv::Mat render(const Scene& scene, const std::function<cubemap::Rigid3d(double)>& world_from_cam,
                 double time, float exposure_gain, uint64_t noise_seed) const;

  const cubemap::CameraModel& camera() const { return camera_; }

 private:
  cubemap::CameraModel camera_;
  RenderOptions options_;
  int samples_per_pixel_;
  std::vector<Eigen::Vector3f> rays_;  ///< per pixel, samples_per_pixel_ unit rays
  std::vector<float> angular_size_;    ///< per pixel, radians per sample
  std::vector<float> vignette_;        ///< per pixel, brightness factor; 0 outside the FoV
};

/// A frame of a covered lens: uniform dark (gray level 6) with Gaussian sensor noise of
/// `noise_sigma` gray levels, the camera's size; the same seed gives the same frame.
cv::Mat covered_lens_frame(const cubemap::CameraModel& camera, double noise_sigma, uint64_t seed);

}  // namespace cubemap_slam::synth
