#include "cubemap/pixel_warp.h"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "pixel_warp_kernels.h"

namespace cubemap {
namespace {

constexpr int kFractionBits = 8;
constexpr float kFractionScale = 1 << kFractionBits;

}  // namespace

PixelWarp PixelWarp::from_map(const cv::Mat& positions, cv::Size source_size) {
  if (positions.type() != CV_32FC2) {
    throw std::invalid_argument("PixelWarp::from_map needs a CV_32FC2 map");
  }
  if (source_size.width < 2 || source_size.height < 2 ||
      static_cast<double>(source_size.width) * source_size.height * 3 > 2e9) {
    throw std::invalid_argument("PixelWarp: the source image is too small or too large");
  }
  const long width = source_size.width, height = source_size.height;
  PixelWarp warp;
  warp.source_size_ = source_size;
  warp.mask_ = cv::Mat::zeros(positions.size(), CV_8UC1);
  warp.row_first_run_.assign(positions.rows + 1, 0);
  for (int y = 0; y < positions.rows; ++y) {
    warp.row_first_run_[y] = static_cast<uint32_t>(warp.runs_.size());
    const cv::Vec2f* row = positions.ptr<cv::Vec2f>(y);
    uint8_t* mask_row = warp.mask_.ptr<uint8_t>(y);
    bool in_run = false;
    for (int x = 0; x < positions.cols; ++x) {
      const float u = row[x][0], v = row[x][1];
      long fu = 0, fv = 0, x0 = 0, y0 = 0;
      bool valid = std::isfinite(u) && std::isfinite(v) && u >= 0.0f && v >= 0.0f;
      if (valid) {
        fu = std::lround(u * kFractionScale);
        fv = std::lround(v * kFractionScale);
        x0 = fu >> kFractionBits;
        y0 = fv >> kFractionBits;
        valid = x0 + 1 < width && y0 + 1 < height;
      }
      if (!valid) {
        in_run = false;
        continue;
      }
      if (!in_run) {
        warp.runs_.push_back(Run{y, x, x, static_cast<uint32_t>(warp.source_index_.size())});
        in_run = true;
      }
      warp.runs_.back().x_end = x + 1;
      warp.source_index_.push_back(static_cast<uint32_t>(y0 * width + x0));
      warp.fraction_x_.push_back(static_cast<uint8_t>(fu & 0xff));
      warp.fraction_y_.push_back(static_cast<uint8_t>(fv & 0xff));
      mask_row[x] = 255;
    }
  }
  warp.row_first_run_[positions.rows] = static_cast<uint32_t>(warp.runs_.size());
  return warp;
}

std::optional<Eigen::Vector2d> PixelWarp::sampled_position(int x, int y) const {
  if (y < 0 || y >= height() || x < 0 || x >= width()) return std::nullopt;
  for (uint32_t r = row_first_run_[y]; r < row_first_run_[y + 1]; ++r) {
    const Run& run = runs_[r];
    if (x >= run.x_begin && x < run.x_end) {
      const size_t k = run.first_sample + (x - run.x_begin);
      const uint32_t index = source_index_[k];
      return Eigen::Vector2d(index % source_size_.width + fraction_x_[k] / 256.0,
                             index / source_size_.width + fraction_y_[k] / 256.0);
    }
  }
  return std::nullopt;
}

template <int kChannels>
void PixelWarp::apply_channels(const cv::Mat& source, cv::Mat& output) const {
  const uint8_t* src = source.ptr<uint8_t>();
  const size_t step = static_cast<size_t>(source_size_.width) * kChannels;
  for (int y = 0; y < height(); ++y) {
    uint8_t* out = output.ptr<uint8_t>(y);
    int done = 0;
    for (uint32_t r = row_first_run_[y]; r < row_first_run_[y + 1]; ++r) {
      const Run& run = runs_[r];
      std::memset(out + done * kChannels, 0, (run.x_begin - done) * kChannels);
      const size_t k = run.first_sample;
      detail::bilinear_scalar<kChannels>(src, step, source_index_.data() + k,
                                         fraction_x_.data() + k, fraction_y_.data() + k,
                                         run.x_end - run.x_begin, out + run.x_begin * kChannels);
      done = run.x_end;
    }
    std::memset(out + done * kChannels, 0, (width() - done) * kChannels);
  }
}

void PixelWarp::apply_gray_paired_rows(const cv::Mat& source, cv::Mat& output) const {
  // Rows y and y + 1 interleaved once per frame: one 32-bit read then holds all four
  // neighbours of a sample. Reused across calls of this thread.
  thread_local std::vector<uint16_t> paired;
  detail::interleave_row_pairs(source.ptr<uint8_t>(), source_size_.width, source_size_.height,
                               paired);
  const detail::PairedRowsKernel kernel = detail::best_paired_rows_kernel();
  for (int y = 0; y < height(); ++y) {
    uint8_t* out = output.ptr<uint8_t>(y);
    int done = 0;
    for (uint32_t r = row_first_run_[y]; r < row_first_run_[y + 1]; ++r) {
      const Run& run = runs_[r];
      std::memset(out + done, 0, run.x_begin - done);
      const size_t k = run.first_sample;
      kernel(paired.data(), source_index_.data() + k, fraction_x_.data() + k,
             fraction_y_.data() + k, run.x_end - run.x_begin, out + run.x_begin);
      done = run.x_end;
    }
    std::memset(out + done, 0, width() - done);
  }
}

void PixelWarp::apply(const cv::Mat& source, cv::Mat& output) const {
  if (source.size() != source_size_) {
    throw std::invalid_argument("image is " + std::to_string(source.cols) + "x" +
                                std::to_string(source.rows) + ", the camera expects " +
                                std::to_string(source_size_.width) + "x" +
                                std::to_string(source_size_.height));
  }
  if (source.type() != CV_8UC1 && source.type() != CV_8UC3) {
    throw std::invalid_argument("image must be 8-bit gray or 8-bit 3-channel colour");
  }
  // The lookup holds pixel indices of a continuous image.
  const cv::Mat continuous = source.isContinuous() ? source : source.clone();
  if (output.data == continuous.data)
    throw std::invalid_argument("PixelWarp: output aliases input");
  output.create(mask_.size(), source.type());
  if (source.type() == CV_8UC1) {
    apply_gray_paired_rows(continuous, output);
  } else {
    apply_channels<3>(continuous, output);
  }
}

}  // namespace cubemap
