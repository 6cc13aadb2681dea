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

std::optional<double> detect_lens_field_of_view(const CameraModel& camera,
                                                const std::vector<cv::Mat>& frames,
                                                const LensFieldOfViewOptions& options) {
  options.validate();
  const Eigen::Vector2i size = image_size(camera);
  const int width = size.x(), height = size.y();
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
  // Pixels and lit pixels per ring and sector (a lens circle the image cuts at its corners).
  std::vector<int> sector_pixels(static_cast<size_t>(bins) * kSectors, 0),
      sector_lit(static_cast<size_t>(bins) * kSectors, 0);
  const double limit = field_of_view_half_angle(camera);
  for (int v = 0; v < height; ++v) {
    const uint8_t* row = brightest.ptr<uint8_t>(v);
    for (int u = 0; u < width; ++u) {
      Eigen::Vector3d ray;
      if (!unproject(camera, Eigen::Vector2d(u, v), &ray) || !(ray.norm() > 0.0)) continue;
      const double angle = std::acos(std::clamp(ray.normalized().z(), -1.0, 1.0));
      if (angle > limit + 1e-9) continue;
      const int b = std::min(bins - 1, static_cast<int>(angle / bin));
      const double around = std::atan2(ray.y(), ray.x()) + M_PI;
      const int sector = std::min(kSectors - 1, static_cast<int>(around / (2.0 * M_PI) * kSectors));
      seen[b].set(sector);
      ++pixels[b];
      lit[b] += row[u] > options.dark_level;
      ++sector_pixels[static_cast<size_t>(b) * kSectors + sector];
      sector_lit[static_cast<size_t>(b) * kSectors + sector] += row[u] > options.dark_level;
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
    if (seen[b].count() >= options.min_ring_coverage * kSectors)
      return 2.0 * b * options.bin_degrees;
    // A lens circle the image shows only in its corners (a lens wider than the image's
    // inscribed circle): an edge only when it is seen in all four quadrants around the axis
    // and dark in every sector there, from this ring through the next degrees; dark scene
    // in a corner or two looks otherwise.
    std::bitset<4> quadrants;
    bool dark_everywhere = true;
    for (int k = b; k < std::min(bins, b + run); ++k) {
      for (int sector = 0; sector < kSectors; ++sector) {
        const size_t at = static_cast<size_t>(k) * kSectors + sector;
        if (sector_pixels[at] == 0) continue;
        quadrants.set(sector * 4 / kSectors);
        if (sector_lit[at] >= options.min_lit_share * sector_pixels[at]) dark_everywhere = false;
      }
    }
    if (quadrants.all() && dark_everywhere) return 2.0 * b * options.bin_degrees;
    return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace cubemap
