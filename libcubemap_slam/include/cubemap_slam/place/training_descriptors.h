#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "cubemap_slam/features/orb_extractor.h"
#include "cubemap_slam/place/bow_vector.h"

namespace cubemap_slam {

/// The ORB descriptors of a frame's features (what `run` extracts on the rig's faces).
std::vector<OrbDescriptor> descriptors_of(const FrameFeatures& features);

/// ORB descriptors of an ordinary (pinhole) photograph, 8-bit gray, with the same detector
/// settings as the face extractor; the photograph is first scaled so that its longer side is
/// at most `max_side` pixels. ORB on such images and on cube faces is the same descriptor:
/// a vocabulary trained on either serves both (the paper's point on BoW and the cubemap).
std::vector<OrbDescriptor> photograph_descriptors(const cv::Mat& gray, const OrbOptions& options,
                                                  int max_side = 1024);

}  // namespace cubemap_slam
