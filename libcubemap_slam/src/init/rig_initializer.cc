#include "cubemap_slam/init/rig_initializer.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <unordered_map>

#include "cubemap/triangulation.h"
#include "cubemap_slam/features/best_match.h"
#include "cubemap_slam/optim/map_optimization.h"

namespace cubemap_slam {
namespace {

constexpr double kDegToRad = M_PI / 180.0;
/// Below this distance (the rig's unit) two camera centres count as one: no depth between them.
constexpr double kSameCentre = 1e-6;

/// A match between a keypoint of camera `camera1` in frame 1 and one of `camera2` in frame 2.
struct RigMatch {
  uint32_t camera1 = 0, camera2 = 0;
  size_t keypoint1 = 0, keypoint2 = 0;
};

/// Each keypoint of camera a in frame 1 searched in camera b of frame 2 around its bearing
/// rotated by the prediction (the translation between the cameras is small against the
/// window), same pyramid level, ratio test, one match per keypoint of frame 2.
std::vector<RigMatch> match_camera_pair(const Rig& rig, const FrameFeatures& frame1,
                                        const FrameFeatures& frame2, uint32_t a, uint32_t b,
                                        const Eigen::Quaterniond& b_from_a,
                                        const RigInitializerOptions& options) {
  const double radius = options.search_radius_fraction * rig.faces().front().width;
  std::vector<int> best_for_2(frame2.size(), BestMatch::kNone);
  std::vector<long> match_of_2(frame2.size(), -1);
  for (size_t i = 0; i < frame1.size(); ++i) {
    const FaceKeypoint& k = frame1.keypoints()[i];
    BestMatch m;
    for (size_t j : search_by_bearing(rig, frame2, b_from_a * k.bearing, radius, k.level, k.level))
      m.offer(hamming_distance(frame1.descriptor(i), frame2.descriptor(j)), j);
    if (!m.accepted(options.max_descriptor_distance, options.ratio, /*strict=*/true)) continue;
    const size_t j = static_cast<size_t>(m.index);
    if (m.best >= best_for_2[j]) continue;  // frame 2's keypoint has a better partner
    best_for_2[j] = m.best;
    match_of_2[j] = static_cast<long>(i);
  }
  std::vector<RigMatch> matches;
  for (size_t j = 0; j < frame2.size(); ++j)
    if (match_of_2[j] >= 0) matches.push_back({a, b, static_cast<size_t>(match_of_2[j]), j});
  return matches;
}

/// Disjoint sets over the keypoints of both frames' cameras (union by index, path halving).
class KeypointSets {
 public:
  int node(int frame, uint32_t camera, size_t keypoint) {
    const uint64_t key = (static_cast<uint64_t>(frame) << 62) |
                         (static_cast<uint64_t>(camera) << 40) | static_cast<uint64_t>(keypoint);
    const auto [it, added] = ids_.emplace(key, static_cast<int>(parent_.size()));
    if (added) {
      parent_.push_back(it->second);
      keypoints_.push_back({frame, camera, keypoint});
    }
    return it->second;
  }
  int find(int x) {
    while (parent_[static_cast<size_t>(x)] != x) {
      parent_[static_cast<size_t>(x)] =
          parent_[static_cast<size_t>(parent_[static_cast<size_t>(x)])];
      x = parent_[static_cast<size_t>(x)];
    }
    return x;
  }
  void join(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent_[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
  }
  size_t size() const { return parent_.size(); }
  const RigKeypoint& keypoint(int x) const { return keypoints_[static_cast<size_t>(x)]; }

 private:
  std::unordered_map<uint64_t, int> ids_;
  std::vector<int> parent_;
  std::vector<RigKeypoint> keypoints_;
};

/// The largest angle at `point` between the rays of two views from different centres.
double largest_parallax(const Eigen::Vector3d& point, const std::vector<Eigen::Vector3d>& centres) {
  double best = 0.0;
  for (size_t i = 0; i < centres.size(); ++i)
    for (size_t j = i + 1; j < centres.size(); ++j) {
      if ((centres[i] - centres[j]).norm() < kSameCentre) continue;
      const Eigen::Vector3d a = (point - centres[i]).normalized();
      const Eigen::Vector3d b = (point - centres[j]).normalized();
      best = std::max(best, std::atan2(a.cross(b).norm(), a.dot(b)));
    }
  return best;
}

}  // namespace

void RigInitializerOptions::validate() const {
  if (!(search_radius_fraction > 0.0) || max_descriptor_distance < 0 ||
      !(ratio > 0.0 && ratio <= 1.0) || min_matches < 8 || min_points < 5 ||
      !(min_parallax_degrees >= 0.0) || !(sigma_px > 0.0) || level_scale_factor < 1.0)
    throw std::invalid_argument("RigInitializerOptions: a value is out of range");
  pose.validate();
  bundle.validate();
}

RigTwoViewInitialization initialize_rig_two_view(const Rig& rig,
                                                 const std::vector<cubemap::Rigid3d>& cam_from_body,
                                                 const RigFrameFeatures& frame1,
                                                 const RigFrameFeatures& frame2,
                                                 const Eigen::Quaterniond& rotation_prior,
                                                 const RigInitializerOptions& options) {
  options.validate();
  RigTwoViewInitialization result;
  const size_t cameras = cam_from_body.size();
  if (cameras < 2 || frame1.size() != cameras || frame2.size() != cameras || !frame1[0] ||
      !frame2[0]) {
    result.reason = "a rig of two or more cameras, camera 0 in both frames";
    return result;
  }
  // Every camera of frame 1 against every camera of frame 2.
  std::vector<RigMatch> matches;
  for (uint32_t a = 0; a < cameras; ++a)
    for (uint32_t b = 0; b < cameras; ++b) {
      if (!frame1[a] || !frame2[b]) continue;
      const Eigen::Quaterniond b_from_a =
          cam_from_body[b].rotation * rotation_prior * cam_from_body[a].rotation.conjugate();
      const std::vector<RigMatch> pair =
          match_camera_pair(rig, *frame1[a], *frame2[b], a, b, b_from_a, options);
      matches.insert(matches.end(), pair.begin(), pair.end());
    }
  result.candidate_matches = matches.size();
  if (matches.size() < options.min_matches) {
    result.reason = "only " + std::to_string(matches.size()) + " rig matches (need " +
                    std::to_string(options.min_matches) + ")";
    return result;
  }

  // The rig's motion from all of them (each camera's measurements on its faces of the rig).
  const int per_camera = static_cast<int>(rig.faces().size());
  const cubemap::RigFaceViews faces = cubemap::RigFaceViews::repeated(rig.faces(), cam_from_body);
  const auto on_rig = [&](const FrameFeatures& f, size_t keypoint, uint32_t camera) {
    cubemap::BearingMeasurement m = f.keypoints()[keypoint].measurement();
    m.face += static_cast<int>(camera) * per_camera;
    return m;
  };
  std::vector<cubemap::BearingCorrespondence> data;
  for (const RigMatch& m : matches)
    data.push_back({on_rig(*frame1[m.camera1], m.keypoint1, m.camera1),
                    on_rig(*frame2[m.camera2], m.keypoint2, m.camera2)});
  cubemap::InlierThreshold threshold;
  threshold.sigma_px = options.sigma_px;
  threshold.level_scale_factor = options.level_scale_factor;
  const cubemap::SinThetaMetric metric(faces.faces, threshold);
  cubemap::GeneralizedRelativePoseOptions pose_options = options.pose;
  pose_options.rotation_prior = rotation_prior;
  const cubemap::GeneralizedRelativePoseResult motion =
      cubemap::estimate_generalized_relative_pose(data, faces, metric, pose_options);
  if (!motion.success) {
    result.reason = "no rig motion fits the matches";
    return result;
  }
  result.rotation = motion.body2_from_body1.rotation;
  const std::vector<cubemap::Rigid3d> body_from_world = {cubemap::Rigid3d(),
                                                         motion.body2_from_body1};
  const auto cam_from_world = [&](int frame, uint32_t camera) {
    return cam_from_body[camera] * body_from_world[static_cast<size_t>(frame)];
  };

  // Tracks: the inlier matches joined through shared keypoints; an inlier between two centres
  // with enough parallax and small reprojection errors makes its track a point.
  const double min_parallax = options.min_parallax_degrees * kDegToRad;
  KeypointSets sets;
  std::vector<char> depth_edge;
  std::vector<std::pair<int, int>> edges;
  for (size_t i = 0; i < matches.size(); ++i) {
    if (!motion.inliers[i]) continue;
    const RigMatch& m = matches[i];
    const cubemap::Rigid3d cam2_from_cam1 =
        cam_from_world(1, m.camera2) * cam_from_world(0, m.camera1).inverse();
    bool good = false;
    if (cam2_from_cam1.translation.norm() >= kSameCentre) {
      cubemap::BearingCorrespondence c = data[i];
      const cubemap::TwoViewTriangulation t =
          cubemap::triangulate_two_view(cam2_from_cam1, c, faces.faces);
      const double bound = std::sqrt(options.bundle.huber_chi2);
      good = t.in_front() && t.parallax >= min_parallax &&
             t.reprojection_error1_px <= bound * threshold.sigma_at(c.view1.level) &&
             t.reprojection_error2_px <= bound * threshold.sigma_at(c.view2.level);
    }
    const int a = sets.node(0, m.camera1, m.keypoint1), b = sets.node(1, m.camera2, m.keypoint2);
    sets.join(a, b);
    edges.push_back({a, b});
    depth_edge.push_back(good);
  }
  std::vector<char> has_depth(sets.size(), 0);
  for (size_t e = 0; e < edges.size(); ++e)
    if (depth_edge[e]) has_depth[static_cast<size_t>(sets.find(edges[e].first))] = 1;
  std::unordered_map<int, std::vector<int>> members;
  for (int x = 0; x < static_cast<int>(sets.size()); ++x) members[sets.find(x)].push_back(x);

  // One point per track with depth, none seen twice by a camera in one frame.
  const FeatureNoise noise{options.sigma_px, options.level_scale_factor};
  BundleProblem problem;
  problem.poses = body_from_world;
  problem.pose_fixed = {1, 0};
  std::vector<std::vector<RigKeypoint>> point_views;
  for (const auto& [root, nodes] : members) {
    if (!has_depth[static_cast<size_t>(root)]) continue;
    std::vector<RigKeypoint> views;
    bool repeated = false;
    for (int x : nodes) {
      const RigKeypoint& k = sets.keypoint(x);
      for (const RigKeypoint& v : views)
        repeated = repeated || (v.frame == k.frame && v.camera == k.camera);
      views.push_back(k);
    }
    if (repeated) continue;
    std::vector<cubemap::PointObservation> rays;
    for (const RigKeypoint& v : views) {
      const RigFrameFeatures& frame = v.frame == 0 ? frame1 : frame2;
      rays.push_back(
          {cam_from_world(v.frame, v.camera), frame[v.camera]->keypoints()[v.keypoint].bearing});
    }
    const std::optional<Eigen::Vector3d> point = cubemap::triangulate_multiview(rays);
    if (!point || !point->allFinite()) continue;
    const int index = static_cast<int>(problem.points.size());
    problem.points.push_back(*point);
    for (const RigKeypoint& v : views) {
      const RigFrameFeatures& frame = v.frame == 0 ? frame1 : frame2;
      problem.observations.push_back(
          {v.frame, index, face_observation(rig, *frame[v.camera], v.keypoint, noise),
           v.camera == 0 ? std::nullopt
                         : std::optional<cubemap::Rigid3d>(cam_from_body[v.camera])});
    }
    point_views.push_back(std::move(views));
  }
  if (problem.points.size() < options.min_points) {
    result.reason = "only " + std::to_string(problem.points.size()) + " rig points (need " +
                    std::to_string(options.min_points) + ")";
    return result;
  }
  // Frame 2's pose and the points; the extrinsics fix the unit.
  if (!bundle_adjust(problem, options.bundle).success) {
    result.reason = "bundle adjustment failed";
    return result;
  }

  // Each point keeps the views it reprojects into (in front); then it needs two centres far
  // enough apart for its depth.
  std::vector<std::vector<size_t>> observations_of(problem.points.size());
  for (size_t o = 0; o < problem.observations.size(); ++o)
    observations_of[static_cast<size_t>(problem.observations[o].point)].push_back(o);
  for (size_t p = 0; p < problem.points.size(); ++p) {
    const Eigen::Vector3d& x = problem.points[p];
    RigInitialPoint point{x, {}};
    std::vector<Eigen::Vector3d> centres, lever_centres;
    bool camera0 = false, other = false;
    for (size_t n = 0; n < observations_of[p].size(); ++n) {
      const BundleObservation& o = problem.observations[observations_of[p][n]];
      const RigKeypoint& v = point_views[p][n];
      const cubemap::Rigid3d& pose = problem.poses[static_cast<size_t>(o.pose)];
      const PointObservation po{x, o.observation, o.camera_from_pose};
      if (!(whitened_squared_error(ResidualMetric::kReprojection, pose, po) <=
            options.bundle.huber_chi2))
        continue;
      const cubemap::Rigid3d cam = cam_from_world(v.frame, v.camera);
      const RigFrameFeatures& frame = v.frame == 0 ? frame1 : frame2;
      if ((cam * x).dot(frame[v.camera]->keypoints()[v.keypoint].bearing) <= 0.0) continue;
      point.views.push_back(v);
      centres.push_back(cam.inverse().translation);
      // The centre as if the rig had only turned: its offset from camera 0 alone.
      lever_centres.push_back(centres.back() -
                              body_from_world[static_cast<size_t>(v.frame)].inverse().translation);
      camera0 = camera0 || v.camera == 0;
      other = other || v.camera != 0;
    }
    if (point.views.size() < 2 || largest_parallax(x, centres) < min_parallax) continue;
    // Its depth is metric only where the cameras' offsets alone give it the parallax: a motion
    // whose translation the matches leave open (a turn before a far scene) fits them at any
    // length, its points as far away.
    result.cross_camera_points +=
        camera0 && other && largest_parallax(x, lever_centres) >= min_parallax;
    result.points.push_back(std::move(point));
  }
  if (result.cross_camera_points < options.min_points) {
    result.reason = "only " + std::to_string(result.cross_camera_points) +
                    " points seen by camera 0 and another camera (need " +
                    std::to_string(options.min_points) + ")";
    result.points.clear();
    return result;
  }
  result.body2_from_body1 = problem.poses[1];
  result.success = true;
  return result;
}

RigStreamInitializer::RigStreamInitializer(const Rig& rig, std::vector<cubemap::Rigid3d> partners,
                                           const RigStreamInitializerOptions& options)
    : rig_(rig), options_(options) {
  options_.two_view.validate();
  cam_from_body_.push_back(cubemap::Rigid3d());
  cam_from_body_.insert(cam_from_body_.end(), partners.begin(), partners.end());
}

void RigStreamInitializer::reset() {
  first_.reset();
  between_.clear();
  prediction_ = Eigen::Quaterniond::Identity();
}

std::optional<RigStreamInitialization> RigStreamInitializer::add(const Frame& frame) {
  if (cam_from_body_.size() < 2) return std::nullopt;
  if (!frame.features || frame.features->size() < options_.min_keypoints) {
    last_failure_ = "too few keypoints in frame " + std::to_string(frame.index);
    reset();
    return std::nullopt;
  }
  if (!first_) {
    first_ = frame;
    return std::nullopt;
  }
  const size_t partners = cam_from_body_.size() - 1;
  RigTwoViewInitialization init =
      initialize_rig_two_view(rig_, cam_from_body_, first_->camera_features(partners),
                              frame.camera_features(partners), prediction_, options_.two_view);
  if (init.rotation) prediction_ = *init.rotation;
  if (init.success) {
    RigStreamInitialization done{std::move(init), *first_, frame, std::move(between_)};
    reset();
    last_failure_.clear();
    return done;
  }
  last_failure_ = "rig: " + init.reason;
  const uint64_t gap = frame.index - first_->index;
  if (init.candidate_matches < options_.two_view.min_matches || gap >= options_.max_frame_gap) {
    reset();
    first_ = frame;
  } else {
    between_.push_back(frame);
  }
  return std::nullopt;
}

}  // namespace cubemap_slam
