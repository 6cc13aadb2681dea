#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace cubemap_slam::synth {

/// An abrupt change of exposure (a gain step of auto exposure or a light switched), which the
/// camera's auto exposure then brings back: factor 1 + (factor - 1) exp(-(t - time_s) / settle_s).
struct GainStep {
  double time_s = 0.0;
  double factor = 1.0;
  double settle_s = 0.5;
};

/// The exposure gain of each frame over time: a smooth drift (a sine of relative amplitude
/// `wave_amplitude` and period `wave_period_s`) times the steps that have happened.
struct ExposureSchedule {
  double wave_amplitude = 0.0;
  double wave_period_s = 7.0;
  std::vector<GainStep> steps;
  double gain(double time_s) const;
};

/// The frame through a gamma curve: 255 (v / 255)^gamma per pixel (1: unchanged).
cv::Mat apply_gamma(const cv::Mat& gray, double gamma);

/// The frame after JPEG compression at `quality` (1..100) and decoding, as a camera that
/// stores JPEG delivers it; `encoded` (optional) receives the file's bytes.
cv::Mat jpeg_round_trip(const cv::Mat& gray, int quality, std::vector<uchar>* encoded = nullptr);

}  // namespace cubemap_slam::synth
