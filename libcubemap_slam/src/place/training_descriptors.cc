#include "cubemap_slam/place/training_descriptors.h"

#include <algorithm>
#include <cstring>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace cubemap_slam {

std::vector<OrbDescriptor> descriptors_of(const FrameFeatures& features) {
  std::vector<OrbDescriptor> out(features.size());
  for (size_t i = 0; i < features.size(); ++i)
    std::memcpy(out[i].data(), features.descriptor(i), 32);
  return out;
}

std::vector<OrbDescriptor> photograph_descriptors(const cv::Mat& gray, const OrbOptions& options,
                                                  int max_side) {
  if (gray.empty() || gray.type() != CV_8UC1)
    throw std::invalid_argument("photograph_descriptors: expected an 8-bit gray image");
  cv::Mat image = gray;
  const int side = std::max(gray.cols, gray.rows);
  if (side > max_side) {
    const double s = static_cast<double>(max_side) / side;
    cv::resize(gray, image, cv::Size(), s, s, cv::INTER_AREA);
  }
  cv::Ptr<cv::ORB> orb = cv::ORB::create(
      options.num_features, static_cast<float>(options.scale_factor), options.num_levels, 31, 0, 2,
      cv::ORB::HARRIS_SCORE, 31, options.initial_fast_threshold);
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
  orb->detectAndCompute(image, cv::noArray(), keypoints, descriptors);
  std::vector<OrbDescriptor> out(static_cast<size_t>(descriptors.rows));
  for (int i = 0; i < descriptors.rows; ++i) std::memcpy(out[i].data(), descriptors.ptr(i), 32);
  return out;
}

}  // namespace cubemap_slam
