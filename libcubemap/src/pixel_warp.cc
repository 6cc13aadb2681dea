#include "cubemap/pixel_warp.h"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace cubemap {
namespace {

constexpr int kFractionBits = 8;
constexpr float kFractionScale = 1 << kFractionBits;

}  // namespace

PixelWarp PixelWarp::from_map(const cv::Mat& positions, cv::Size source_size) {
  if (positions.type() != CV_32FC2) {
    throw std::invalid_argument("PixelWarp::from_map needs a CV_32FC2 map");
  }
  if (source_size.width < 2 || source_size.height < 2 || source_size.width > 65535 ||
      source_size.height > 65535) {
    throw std::invalid_argument("PixelWarp: source size must lie in [2, 65535]");
  }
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
      bool valid = std::isfinite(u) && std::isfinite(v) && u >= 0.0f && v >= 0.0f;
      Sample sample{};
      if (valid) {
        const long fu = std::lround(u * kFractionScale);
        const long fv = std::lround(v * kFractionScale);
        const long x0 = fu >> kFractionBits, y0 = fv >> kFractionBits;
        valid = x0 + 1 < source_size.width && y0 + 1 < source_size.height;
        sample = Sample{static_cast<uint16_t>(x0), static_cast<uint16_t>(y0),
                        static_cast<uint8_t>(fu & 0xff), static_cast<uint8_t>(fv & 0xff)};
      }
      if (valid) {
        if (!in_run) {
          warp.runs_.push_back(Run{y, x, x, static_cast<uint32_t>(warp.samples_.size())});
          in_run = true;
        }
        warp.runs_.back().x_end = x + 1;
        warp.samples_.push_back(sample);
        mask_row[x] = 255;
      } else {
        in_run = false;
      }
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
      const Sample& s = samples_[run.first_sample + (x - run.x_begin)];
      return Eigen::Vector2d(s.x + s.fx / 256.0, s.y + s.fy / 256.0);
    }
  }
  return std::nullopt;
}

template <int kChannels>
void PixelWarp::apply_channels(const cv::Mat& source, cv::Mat& output) const {
  const uint8_t* src = source.ptr<uint8_t>();
  const size_t step = source.step[0];
  const size_t row_bytes = static_cast<size_t>(width()) * kChannels;
  for (int y = 0; y < height(); ++y) {
    uint8_t* out = output.ptr<uint8_t>(y);
    int written_to = 0;  // pixels [0, written_to) of this row are done
    for (uint32_t r = row_first_run_[y]; r < row_first_run_[y + 1]; ++r) {
      const Run& run = runs_[r];
      std::memset(out + written_to * kChannels, 0, (run.x_begin - written_to) * kChannels);
      const Sample* sample = samples_.data() + run.first_sample;
      uint8_t* dst = out + run.x_begin * kChannels;
      for (int x = run.x_begin; x < run.x_end; ++x, ++sample, dst += kChannels) {
        const uint8_t* p = src + sample->y * step + sample->x * kChannels;
        const int fx = sample->fx, fy = sample->fy;
        for (int c = 0; c < kChannels; ++c) {
          const int p00 = p[c], p01 = p[c + kChannels];
          const int p10 = p[c + step], p11 = p[c + step + kChannels];
          const int top = (p00 << kFractionBits) + (p01 - p00) * fx;
          const int bottom = (p10 << kFractionBits) + (p11 - p10) * fx;
          dst[c] = static_cast<uint8_t>(
              ((top << kFractionBits) + (bottom - top) * fy + (1 << 15)) >> 16);
        }
      }
      written_to = run.x_end;
    }
    std::memset(out + written_to * kChannels, 0, row_bytes - written_to * kChannels);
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
  output.create(mask_.size(), source.type());
  if (source.type() == CV_8UC1) {
    apply_channels<1>(source, output);
  } else {
    apply_channels<3>(source, output);
  }
}

}  // namespace cubemap
