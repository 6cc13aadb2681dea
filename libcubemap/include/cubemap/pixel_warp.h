#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

namespace cubemap {

/// A precomputed bilinear lookup from every pixel of an output image into a source image,
/// in 8-bit fixed point (1/256 pixel), stored only for the valid output pixels as runs along
/// rows. Pixels outside the valid region are written as 0 and marked 0 in mask().
class PixelWarp {
 public:
  PixelWarp() = default;

  /// Builds the lookup from a CV_32FC2 map of source (u, v) positions per output pixel; a
  /// NaN or a position without four source neighbours marks the output pixel invalid.
  static PixelWarp from_map(const cv::Mat& source_positions, cv::Size source_size);

  /// Samples `source` (CV_8UC1 or CV_8UC3, of source_size()) into `output`, which is
  /// (re)allocated when its size or type differ. Throws std::invalid_argument otherwise.
  void apply(const cv::Mat& source, cv::Mat& output) const;

  /// CV_8UC1, 255 where the output pixel has a valid sample.
  const cv::Mat& mask() const { return mask_; }
  /// The source position the lookup samples for output pixel (x, y), after fixed-point
  /// rounding; empty where the pixel is invalid.
  std::optional<Eigen::Vector2d> sampled_position(int x, int y) const;

  int width() const { return mask_.cols; }
  int height() const { return mask_.rows; }
  cv::Size source_size() const { return source_size_; }
  size_t valid_pixel_count() const { return source_index_.size(); }

 private:
  /// Output pixels [x_begin, x_end) of row y, whose samples start at first_sample.
  struct Run {
    int y;
    int x_begin;
    int x_end;
    uint32_t first_sample;
  };
  template <int kChannels>
  void apply_channels(const cv::Mat& source, cv::Mat& output) const;
  void apply_gray_paired_rows(const cv::Mat& source, cv::Mat& output) const;

  cv::Size source_size_;
  cv::Mat mask_;
  // Per valid output pixel, in run order: the source pixel index y0 * width + x0 of the
  // top-left neighbour and the fractional position in 1/256 pixel.
  std::vector<uint32_t> source_index_;
  std::vector<uint8_t> fraction_x_;
  std::vector<uint8_t> fraction_y_;
  std::vector<Run> runs_;
  std::vector<uint32_t> row_first_run_;  ///< runs of row y: [row_first_run_[y], [y+1])
};

}  // namespace cubemap
