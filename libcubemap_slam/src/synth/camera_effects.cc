#include "cubemap_slam/synth/camera_effects.h"

#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

namespace cubemap_slam::synth {

double ExposureSchedule::gain(double t) const {
  double g = 1.0 + wave_amplitude * std::sin(2.0 * M_PI * t / wave_period_s);
  for (const GainStep& s : steps) {
    if (t >= s.time_s) g *= 1.0 + (s.factor - 1.0) * std::exp(-(t - s.time_s) / s.settle_s);
  }
  return g;
}

cv::Mat apply_gamma(const cv::Mat& gray, double gamma) {
  if (gamma <= 0.0) throw std::invalid_argument("gamma must be positive");
  if (gamma == 1.0) return gray.clone();
  cv::Mat table(1, 256, CV_8U);
  for (int v = 0; v < 256; ++v)
    table.at<uchar>(v) = cv::saturate_cast<uchar>(255.0 * std::pow(v / 255.0, gamma));
  cv::Mat out;
  cv::LUT(gray, table, out);
  return out;
}

cv::Mat jpeg_round_trip(const cv::Mat& gray, int quality, std::vector<uchar>* encoded) {
  if (quality < 1 || quality > 100)
    throw std::invalid_argument("JPEG quality must lie in [1, 100]");
  std::vector<uchar> bytes;
  if (!cv::imencode(".jpg", gray, bytes, {cv::IMWRITE_JPEG_QUALITY, quality}))
    throw std::runtime_error("JPEG encoding failed");
  cv::Mat decoded = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  if (encoded) *encoded = std::move(bytes);
  return decoded;
}

}  // namespace cubemap_slam::synth
