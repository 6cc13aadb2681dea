#include "cubemap/lens_field_of_view.h"

#include <algorithm>
#include <bitset>
#include <cmath>
#include <stdexcept>

namespace cubemap {

void LensFieldOfViewOptions::validate() const {
  if (dark_level < 0 || dark_level > 254 || !(bin_degrees > 0.0) ||
      !(min_lit_share > 0.0 && min_lit_share < 1.0) || !(dark_run_degrees >= bin_degrees) ||
      !(min_angle_degrees >= 0.0) || !(min_ring_coverage >= 0.0 && min_ring_coverage <= 1.0)) {
    throw std::invalid_argument("LensFieldOfViewOptions: a value is out of range");
  }
}

std::optional<double> detect_lens_field_of_view(const OcamModel& camera,
                                                const std::vector<cv::Mat>& frames,
                                                const LensFieldOfViewOptions& options) {
  options.validate();
  const int width = camera.width(), height = camera.height();
  cv::Mat brightest = cv::Mat::zeros(height, width, CV_8UC1);
  size_t used = 0;
  for (const cv::Mat& frame : frames) {
    if (frame.type() != CV_8UC1 || frame.cols != width || frame.rows != height) continue;
    cv::max(brightest, frame, brightest);
    ++used;
  }
  if (used == 0) return std::nullopt;
  // Rings by the angle off the axis, out to the largest angle any pixel's ray has.
  const double bin = options.bin_degrees * M_PI / 180.0;
  const int bins = static_cast<int>(std::ceil(M_PI / bin)) + 1;
  std::vector<long> pixels(bins, 0), lit(bins, 0);
  // Which of the sectors around the axis each ring has pixels in (how much of it is seen).
  constexpr int kSectors = 72;
  std::vector<std::bitset<kSectors>> seen(bins);
  const double limit = camera.max_angle();
  for (int v = 0; v < height; ++v) {
    const uint8_t* row = brightest.ptr<uint8_t>(v);
    for (int u = 0; u < width; ++u) {
      const Eigen::Vector3d ray = camera.unproject(Eigen::Vector2d(u, v));
      const double angle = std::acos(std::clamp(ray.normalized().z(), -1.0, 1.0));
      if (angle > limit + 1e-9) continue;
      const int b = std::min(bins - 1, static_cast<int>(angle / bin));
      const double around = std::atan2(ray.y(), ray.x()) + M_PI;
      seen[b].set(std::min(kSectors - 1, static_cast<int>(around / (2.0 * M_PI) * kSectors)));
      ++pixels[b];
      lit[b] += row[u] > options.dark_level;
    }
  }
  auto lit_ring = [&](int b) {
    return pixels[b] > 0 && lit[b] >= options.min_lit_share * static_cast<double>(pixels[b]);
  };
  const int first = static_cast<int>(std::ceil(options.min_angle_degrees / options.bin_degrees));
  const int run = static_cast<int>(std::ceil(options.dark_run_degrees / options.bin_degrees));
  int last_lit = -1;
  for (int b = 0; b < std::min(first, bins); ++b)
    if (lit_ring(b)) last_lit = b;
  if (last_lit < 0) return std::nullopt;  // dark around the axis: nothing to go by
  for (int b = first; b < bins; ++b) {
    if (pixels[b] == 0) continue;  // past the image
    if (lit_ring(b)) {
      last_lit = b;
      continue;
    }
    // A dark ring: the edge when the next degrees with pixels are dark too.
    bool dark_after = true;
    for (int k = b + 1; k < std::min(bins, b + run); ++k)
      if (lit_ring(k)) dark_after = false;
    if (!dark_after) continue;
    // A lens circle the image shows only in its corners is no edge to go by (dark scene
    // there looks the same).
    if (seen[b].count() < options.min_ring_coverage * kSectors) return std::nullopt;
    return 2.0 * b * options.bin_degrees;
  }
  return std::nullopt;
}

}  // namespace cubemap
