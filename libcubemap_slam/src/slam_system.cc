#include "cubemap_slam/slam_system.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "cubemap/camera_models/camera_file.h"
#include "cubemap_slam/loop/loop_correction.h"
#include "cubemap_slam/mapping/map_culling.h"

namespace cubemap_slam {
namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

/// The first line where two texts differ, as "'a' here, 'b' in the map".
std::string first_difference(const std::string& ours, const std::string& theirs) {
  std::istringstream a(ours), b(theirs);
  std::string la, lb;
  while (true) {
    const bool more_a = static_cast<bool>(std::getline(a, la));
    const bool more_b = static_cast<bool>(std::getline(b, lb));
    if (!more_a && !more_b) return "";
    if (!more_a) la = "(end)";
    if (!more_b) lb = "(end)";
    if (la != lb) return "'" + la + "' here, '" + lb + "' in the map";
  }
}

}  // namespace

SystemOptions system_options(const Settings& settings, bool mapping_thread) {
  SystemOptions o;
  o.mapping_thread = mapping_thread;
  // Without the thread, mapping is always idle when tracking asks, and ORB-SLAM's rule would
  // make nearly every frame a keyframe; keyframes at least 3 frames apart are about what the
  // thread sustains at 30 frames/s (docs/results.md).
  if (!mapping_thread) o.tracking.keyframes.min_frames = 3;
  o.tracking.initializer.two_view = settings.initializer;
  o.tracking.initializer.two_view.metric = settings.inlier_metric;
  o.tracking.rig_initializer.two_view = settings.rig_initializer;
  o.tracking.rig_initializer.two_view.sigma_px = settings.initializer.sigma_px;
  o.tracking.rig_initializer.two_view.level_scale_factor = settings.orb.scale_factor;
  o.tracking.partner_tracking_below = static_cast<size_t>(settings.partner_tracking_below);
  o.tracking.pose.metric = settings.metric;
  o.tracking.noise.level_scale_factor = settings.orb.scale_factor;
  o.mapping.noise = o.tracking.noise;
  o.mapping.bundle.metric = settings.metric;
  o.mapping.creation.epipolar_metric = settings.inlier_metric;
  o.mapping.creation.epipolar.level_scale_factor = settings.orb.scale_factor;
  for (ProjectionSearchOptions* search : {&o.tracking.motion_search, &o.tracking.local_search}) {
    search->level_scale_factor = settings.orb.scale_factor;
    search->num_levels = settings.orb.num_levels;
  }
  o.mapping.fusion.num_levels = settings.orb.num_levels;
  for (ProjectionSearchOptions* search :
       {&o.tracking.relocalization.wide_search, &o.tracking.relocalization.narrow_search}) {
    search->level_scale_factor = settings.orb.scale_factor;
    search->num_levels = settings.orb.num_levels;
  }
  const LoopClosingSettings& loop = settings.loop_closing;
  o.loop_closing.enabled = loop.enabled;
  o.loop_closing.detection.min_consistency = static_cast<size_t>(loop.min_consistency);
  o.loop_closing.detection.query.min_shared_ratio = loop.min_shared_words;
  o.loop_closing.detection.keyframes_after_loop = static_cast<size_t>(loop.keyframes_after_loop);
  o.loop_closing.matching.min_bow_matches = static_cast<size_t>(loop.min_word_matches);
  o.loop_closing.matching.min_ransac_inliers = static_cast<size_t>(loop.min_sim3_inliers);
  o.loop_closing.matching.min_refined_inliers = static_cast<size_t>(loop.min_sim3_inliers);
  o.loop_closing.matching.min_inliers = static_cast<size_t>(loop.min_inliers);
  o.loop_closing.matching.max_correction_ratio = loop.max_correction;
  o.loop_closing.matching.verify_keyframes = static_cast<size_t>(loop.verify_keyframes);
  o.loop_closing.matching.rigid_when_metric = loop.rigid_when_metric;
  o.loop_closing.matching.min_verify_matches = static_cast<size_t>(loop.min_verify_matches);
  o.loop_closing.matching.min_inlier_share = loop.min_inlier_share;
  o.loop_closing.matching.search.level_scale_factor = settings.orb.scale_factor;
  o.loop_closing.matching.search.num_levels = settings.orb.num_levels;
  o.loop_closing.correction.fusion.num_levels = settings.orb.num_levels;
  o.loop_closing.correction.min_essential_weight = loop.min_essential_weight;
  o.loop_closing.global_bundle_adjustment = loop.global_ba;
  o.loop_closing.global_bundle.max_iterations = loop.global_ba_iterations;
  o.loop_closing.global_bundle.metric = settings.metric;
  o.final_bundle_adjustment = settings.final_ba;
  o.tracking.atlas = settings.atlas;
  o.loop_closing.merge_maps = settings.merge_maps;
  o.final_bundle.max_iterations = settings.final_ba_iterations;
  o.final_bundle.metric = settings.metric;
  return o;
}

namespace {

/// Throws std::invalid_argument unless `image` is 8-bit gray of the camera's size.
void check_gray_image(const cv::Mat& image, const cubemap::CameraModel& camera,
                      const std::string& whose) {
  const Eigen::Vector2i size = cubemap::image_size(camera);
  if (image.type() == CV_8UC1 && image.cols == size.x() && image.rows == size.y()) return;
  throw std::invalid_argument("expected " + (whose.empty() ? std::string("an") : whose) +
                              " 8-bit gray image of " + std::to_string(size.x()) + "x" +
                              std::to_string(size.y()) + ", got " + std::to_string(image.cols) +
                              "x" + std::to_string(image.rows) + " with " +
                              std::to_string(image.channels()) + " channel(s)");
}

}  // namespace

int SlamSystem::cube_directions() const {
  unsigned directions = cubemap_slam::cube_directions(*rig_);
  for (const Partner& partner : partners_)
    directions |= cubemap_slam::cube_directions(*partner.rig, partner.partner_from_cam);
  int n = 0;
  for (; directions; directions &= directions - 1) ++n;
  return n;
}

SlamSystem::SlamSystem(const cubemap::CameraModel& camera, const Settings& settings,
                       const SystemOptions& options)
    : camera_(camera) {
  rig_ = std::make_unique<Rig>(make_rig(settings, camera_));
  extractor_ = std::make_unique<OrbExtractor>(*rig_, settings.orb);
  TrackingOptions tracking = options.tracking;
  if (!options.partners.empty() && !rig_->is_cube())
    throw std::invalid_argument("partner cameras need the cube rig (Rig.type: cube)");
  tracking.partners.clear();
  for (const SystemOptions::PartnerCamera& p : options.partners) {
    Partner partner{p.camera, nullptr, nullptr, p.partner_from_cam};
    partner.rig = std::make_unique<Rig>(
        Rig::cube(partner.camera, rig_->faces().front().width, rig_->margin()));
    partner.extractor = std::make_unique<OrbExtractor>(*partner.rig, settings.orb);
    partners_.push_back(std::move(partner));
    tracking.partners.push_back(p.partner_from_cam);
  }
  tracking.stereo.matching.epipolar.level_scale_factor = settings.orb.scale_factor;
  vocabulary_ = options.vocabulary;
  if (vocabulary_ && !vocabulary_->empty())
    database_ = std::make_unique<KeyframeDatabase>(*vocabulary_);
  mapper_ = std::make_unique<LocalMapper>(map_, *rig_, options.mapping, database_.get());
  if (database_ && options.loop_closing.enabled && !options.localization_only) {
    LoopClosingOptions loop = options.loop_closing;
    loop.correction.noise = options.mapping.noise;
    if (!options.partners.empty()) loop.global_bundle.keep_scale = false;
    loop_closer_ = std::make_unique<LoopCloser>(map_, *rig_, *database_, *mapper_, loop);
    mapper_->set_keyframe_listener([this](KeyFrameId kf) { loop_closer_->enqueue(kf); });
  }
  tracking.localization_only = options.localization_only;
  tracker_ = std::make_unique<Tracker>(map_, *rig_, *mapper_, tracking, database_.get());
  final_bundle_adjustment_ = options.final_bundle_adjustment && !options.localization_only;
  final_bundle_ = options.final_bundle;
  // One fixed keyframe: the scale is the problem's gauge, unless a stereo partner's
  // measurements (attached to their keyframes) fix it.
  final_bundle_.keep_scale = options.partners.empty();
  final_bundle_.stop = nullptr;
  final_bundle_.validate();
  noise_ = options.mapping.noise;
  if (options.mapping_thread) {
    if (loop_closer_) loop_closer_->start();
    mapper_->start();
  }
}

SlamSystem::~SlamSystem() {
  try {
    stop_threads();  // no final BA: the run did not end normally
  } catch (...) {
    // finish() was not called and mapping failed: nothing left to report it to.
  }
}

FrameReport SlamSystem::process(const cv::Mat& fisheye_gray, uint64_t index, double timestamp) {
  return track(prepare(fisheye_gray), index, timestamp);
}

PreparedFrame SlamSystem::prepare(const cv::Mat& fisheye_gray,
                                  const std::vector<cv::Mat>& partner_grays) const {
  if (partner_grays.size() != partners_.size())
    throw std::invalid_argument("prepare: " + std::to_string(partner_grays.size()) +
                                " partner images for " + std::to_string(partners_.size()) +
                                " partner cameras");
  PreparedFrame frame = prepare(fisheye_gray);
  frame.partner_features.resize(partners_.size());
  for (size_t k = 0; k < partners_.size(); ++k) {
    const cv::Mat& gray = partner_grays[k];
    if (gray.empty()) continue;
    check_gray_image(gray, partners_[k].camera, "partner camera " + std::to_string(k + 1) + "'s");
    // The rig and extractor are const and outlive every frame tracked by this system.
    frame.partner_features[k] = std::make_shared<const DeferredFeatures>(
        [rig = partners_[k].rig.get(), extractor = partners_[k].extractor.get(), gray] {
          RigImages images;
          rig->render(gray, images);
          return extractor->extract(images);
        });
  }
  return frame;
}

PreparedFrame SlamSystem::prepare(const cv::Mat& fisheye_gray) const {
  check_gray_image(fisheye_gray, camera_, "");
  PreparedFrame frame;
  auto start = std::chrono::steady_clock::now();
  RigImages images;
  rig_->render(fisheye_gray, images);
  frame.remap = seconds_since(start);
  start = std::chrono::steady_clock::now();
  frame.features = std::make_shared<const FrameFeatures>(extractor_->extract(images));
  frame.features_s = seconds_since(start);
  return frame;
}

FrameReport SlamSystem::track(PreparedFrame frame, uint64_t index, double timestamp) {
  FrameReport report;
  report.timing.remap = frame.remap;
  report.timing.features = frame.features_s;
  report.keypoints = frame.features ? frame.features->size() : 0;
  report.features = frame.features;
  const auto start = std::chrono::steady_clock::now();
  Frame input(index, timestamp, std::move(frame.features));
  input.partner_features = std::move(frame.partner_features);
  report.tracked = tracker_->track(input);
  report.timing.tracking = seconds_since(start);
  // Partners described during tracking: their time counts as features, not tracking.
  for (const std::shared_ptr<const DeferredFeatures>& partner : input.partner_features)
    if (partner && partner->computed()) {
      report.timing.features += partner->seconds();
      report.timing.tracking -= partner->seconds();
    }
  report.timing.mapping_wait = report.tracked.mapping_wait_s;
  // The map of the atlas each posed frame is in.
  const auto place = [&](TrackedFrame& t) {
    t.map = map_.active_map();
    if (t.reference)
      if (const auto m = map_.map_of(*t.reference)) t.map = *m;
  };
  place(report.tracked);
  for (TrackedFrame& e : report.tracked.earlier) place(e);
  // Frames of a map a reset discarded drop out of the trajectories by themselves.
  recorder_.record(report.tracked);
  return report;
}

MapProvenance SlamSystem::provenance() const {
  MapProvenance p;
  p.camera = cubemap::camera_file_text(camera_);
  p.rig = rig_signature(*rig_);
  p.num_faces = static_cast<int>(rig_->faces().size());
  p.face_size = rig_->faces().front().width;
  p.num_levels = extractor_->options().num_levels;
  p.scale_factor = extractor_->options().scale_factor;
  p.vocabulary_checksum = vocabulary_ ? vocabulary_->checksum() : 0;
  return p;
}

SavedMap SlamSystem::saved_map() const { return SavedMap{provenance(), map_.contents()}; }

void SlamSystem::load_map(SavedMap saved) {
  const MapProvenance ours = provenance();
  const MapProvenance& theirs = saved.built_with;
  if (ours.camera != theirs.camera)
    throw std::invalid_argument("the map was built with another camera: " +
                                first_difference(ours.camera, theirs.camera));
  if (ours.rig != theirs.rig || ours.num_faces != theirs.num_faces ||
      ours.face_size != theirs.face_size)
    throw std::invalid_argument("the map was built with another rig: " + ours.rig + " here, " +
                                theirs.rig + " in the map");
  if (ours.num_levels != theirs.num_levels || ours.scale_factor != theirs.scale_factor) {
    std::ostringstream s;
    s << "the map was built with another ORB pyramid: " << ours.num_levels << " levels of "
      << ours.scale_factor << " here, " << theirs.num_levels << " of " << theirs.scale_factor
      << " in the map";
    throw std::invalid_argument(s.str());
  }
  if (!database_)
    throw std::invalid_argument("a loaded map needs a vocabulary to relocalize in it");
  if (theirs.vocabulary_checksum != 0 && ours.vocabulary_checksum != theirs.vocabulary_checksum) {
    std::ostringstream s;
    s << std::hex << "the map was built with another vocabulary: checksum "
      << ours.vocabulary_checksum << " here, " << theirs.vocabulary_checksum << " in the map";
    throw std::invalid_argument(s.str());
  }
  if (map_.num_keyframes() > 0)
    throw std::invalid_argument("a map is loaded before the first frame");
  attach_bearings(saved.map, *rig_);
  // Words of every keyframe, computed in parallel and added in id order.
  std::vector<KeyframeWords> words(saved.map.keyframes.size());
  cv::parallel_for_(cv::Range(0, static_cast<int>(words.size())), [&](const cv::Range& range) {
    for (int i = range.start; i < range.end; ++i) {
      const KeyFrame& kf = saved.map.keyframes[i];
      words[i] =
          kf.features ? words_of(*vocabulary_, *kf.features, kf.id) : KeyframeWords{kf.id, {}, {}};
    }
  });
  std::vector<uint32_t> saved_cameras;
  for (const KeyFrame& kf : saved.map.keyframes) saved_cameras.push_back(kf.camera);
  const KeyFrameId first_of_run = saved.map.next_keyframe_id;
  map_.restore(std::move(saved.map));
  if (loop_closer_) loop_closer_->set_first_keyframe_of_run(first_of_run);
  // A partner camera's keyframe for guided matching only, as in a live run.
  for (size_t i = 0; i < words.size(); ++i) {
    if (saved_cameras[i] == 0)
      database_->add(std::move(words[i]));
    else
      database_->add_unindexed(std::move(words[i]));
  }
  tracker_->start_in_loaded_map();
}

void SlamSystem::finish() {
  stop_threads();
  if (finished_) return;
  finished_ = true;
  if (final_bundle_adjustment_) run_final_bundle();
}

void SlamSystem::stop_threads() {
  std::exception_ptr mapping_error;
  try {
    mapper_->finish();  // its last keyframes still go to loop closing
  } catch (...) {
    mapping_error = std::current_exception();
  }
  if (loop_closer_) loop_closer_->finish();
  if (mapping_error) std::rethrow_exception(mapping_error);
}

void SlamSystem::run_final_bundle() {
  const auto start = std::chrono::steady_clock::now();
  FinalBundleStats& s = final_bundle_stats_;
  before_final_bundle_ = trajectory();
  // Each map of the atlas on its own (they share nothing), with its first keyframe fixed.
  s.success = true;
  for (const MapId which : map_.map_ids()) {
    const size_t keyframes = map_.num_keyframes(which);
    s.keyframes += keyframes;
    if (keyframes < 2) continue;
    // ORB-SLAM's two rounds of a local BA, over the whole map: half the iterations, the
    // observations left beyond chi2 removed, the other half.
    BundleOptions round = final_bundle_;
    round.max_iterations = std::max(1, final_bundle_.max_iterations / 2);
    s.ran = true;
    double last_cost = 0.0;
    for (int r = 0; r < 2; ++r) {
      BundleResult result;
      const MapCorrection correction =
          global_bundle_adjustment(map_, which, *rig_, noise_, round, &result);
      if (r == 0) s.initial_cost += result.initial_cost;
      if (!result.success) {
        s.success = false;
        break;
      }
      s.iterations += result.iterations;
      last_cost = result.final_cost;
      if (std::abs(std::log(result.scale_change)) > std::abs(std::log(s.scale_change)))
        s.scale_change = result.scale_change;
      if (r == 0) s.points += correction.points.size();
      {
        const auto update = map_.hold_for_update();
        map_.apply_correction(correction);
      }
      s.outlier_observations += remove_outlier_observations(map_, *rig_, map_.keyframe_ids(which),
                                                            round.metric, noise_, round.huber_chi2);
    }
    s.final_cost += last_cost;
  }
  if (!s.ran) {
    s.success = false;
    before_final_bundle_.clear();
  }
  s.seconds = seconds_since(start);
}

MapId SlamSystem::main_map() const {
  const std::vector<KeyFrameId> ids = map_.keyframe_ids();
  if (ids.empty()) return map_.active_map();
  return map_.map_of(ids.front()).value_or(map_.active_map());
}

}  // namespace cubemap_slam
