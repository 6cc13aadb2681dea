#include "cubemap_slam/tracking/keyframe_matching.h"

#include <map>

#include "cubemap_slam/features/best_match.h"

namespace cubemap_slam {

size_t match_frame_to_keyframe(Frame& frame, const KeyFrame& kf,
                               const DescriptorMatchOptions& options) {
  if (!frame.features || !kf.features) return 0;
  const FrameFeatures& f = *frame.features;
  const FrameFeatures& k = *kf.features;
  std::vector<int> best_for_frame(f.size(), BestMatch::kNone);
  std::vector<long> match_of_frame(f.size(), -1);  // keyframe keypoint
  for (size_t i = 0; i < kf.points.size(); ++i) {
    if (kf.points[i] == kNoMapPoint) continue;
    const uint8_t* d = k.descriptor(i);
    BestMatch m;
    for (size_t j = 0; j < f.size(); ++j)
      if (frame.points[j] == kNoMapPoint) m.offer(hamming_distance(d, f.descriptor(j)), j);
    if (!m.accepted(options.max_descriptor_distance, options.ratio)) continue;
    if (m.best >= best_for_frame[m.index]) continue;
    best_for_frame[m.index] = m.best;
    match_of_frame[m.index] = static_cast<long>(i);
  }
  // Rotation consistency, per face of the frame's keypoint.
  std::map<int, std::vector<size_t>> by_face;
  for (size_t j = 0; j < f.size(); ++j)
    if (match_of_frame[j] >= 0) by_face[f.keypoints()[j].face].push_back(j);
  size_t matched = 0;
  for (const auto& [face, js] : by_face) {
    std::vector<float> change;
    for (size_t j : js)
      change.push_back(f.keypoints()[j].angle - k.keypoints()[match_of_frame[j]].angle);
    const std::vector<char> keep =
        options.check_orientation ? rotation_consistent(change) : std::vector<char>(js.size(), 1);
    for (size_t n = 0; n < js.size(); ++n) {
      if (!keep[n]) continue;
      frame.points[js[n]] = kf.points[match_of_frame[js[n]]];
      ++matched;
    }
  }
  return matched;
}

}  // namespace cubemap_slam
