#include "run_command.h"

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <thread>
#include <tuple>

#include "camera_loading.h"
#include "cubemap/lens_field_of_view.h"
#include "cubemap_slam/eval/trajectory_evaluation.h"
#include "cubemap_slam/eval/trajectory_plot.h"
#include "cubemap_slam/io/atomic_file.h"
#include "cubemap_slam/io/map_file.h"
#include "cubemap_slam/io/rig_dataset.h"
#include "cubemap_slam/lap_timer.h"
#include "cubemap_slam/ordered_prefetcher.h"
#include "cubemap_slam/place/vocabulary_io.h"
#include "cubemap_slam/settings.h"
#include "cubemap_slam/slam_system.h"
#include "frame_source.h"
#include "image_files.h"
#include "live_viewer.h"
#include "memory_usage.h"
#include "progress.h"
#include "report_page.h"
#include "run_outputs.h"

namespace cubemap_cli {
using namespace cubemap_slam;
namespace fs = std::filesystem;

namespace {

volatile std::sig_atomic_t g_interrupted = 0;
void on_interrupt(int) { g_interrupted = 1; }

struct RunOptions {
  std::string dataset, images, timestamps, video, calib, settings, out;
  double fps = 0.0;
  double fov = 0.0;  ///< degrees; 0: Camera.fov, the camera file, or the lens circle
  std::string metric, rig, frames;
  std::string cameras;  ///< of a rig dataset: "N" (monocular) or "N,M[,K...]" (N's partners)
  bool track_partners = false;  ///< the partners' faces in every frame's tracking
  bool no_mapping_thread = false;
  int write_every = 100;
  std::string vocab;
  bool no_relocalization = false;
  bool no_loop_closing = false;
  bool no_atlas = false;
  bool realtime = false;  ///< track each frame no sooner than its timestamp after the first
  std::string save_map, load_map;
  bool localize = false;  ///< track in the loaded map without mapping
  bool no_report = false;
  bool viewer = false;
};

/// The vocabulary `run` uses without --vocab: $CUBEMAP_VOCABULARY, the one installed beside
/// the tool (PREFIX/share/cubemap_slam), or the one in the source tree it was built from.
std::string default_vocabulary_path() {
  if (const char* env = std::getenv("CUBEMAP_VOCABULARY"); env && *env) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / CUBEMAP_INSTALLED_VOCABULARY;
    if (fs::exists(installed, ec)) return installed.string();
  }
  return CUBEMAP_SOURCE_VOCABULARY;
}

double milliseconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

std::shared_ptr<const Vocabulary> load_vocabulary(const RunOptions& o) {
  if (o.no_relocalization) return nullptr;
  const std::string path = o.vocab.empty() ? default_vocabulary_path() : o.vocab;
  if (o.vocab.empty() && !fs::exists(path)) {
    std::cerr << "run: warning: no vocabulary at " << path
              << " (give --vocab): relocalization is off" << std::endl;
    return nullptr;
  }
  const auto start = std::chrono::steady_clock::now();
  auto vocabulary = std::make_shared<const Vocabulary>(read_vocabulary(path));
  std::cout << "run: vocabulary " << path << ": " << vocabulary->num_words() << " words, read in "
            << milliseconds_since(start) << " ms" << std::endl;
  return vocabulary;
}

/// Counts and frames of the tracking events, for the progress line and stats.json.
struct EventLog {
  size_t lost = 0, relocalized = 0, recovered = 0, resets = 0, uninformative_frames = 0;
  TrackingState previous = TrackingState::kNotInitialized;
  std::vector<std::pair<uint64_t, std::string>> events;  // frame, event (uninformative runs once)
  bool in_uninformative_run = false;

  /// Counts the frame's event; true when it is listed (every event, but only the first of
  /// a run of uninformative frames), which is also when it deserves a line of its own.
  bool add(uint64_t frame, const TrackedFrame& t) {
    const bool uninformative = t.event == TrackingEvent::kUninformative;
    if (uninformative) ++uninformative_frames;
    // Every loss counts, also the one on a frame without information.
    if (previous == TrackingState::kOk && t.state == TrackingState::kLost) ++lost;
    previous = t.state;
    if (t.event == TrackingEvent::kRelocalized) ++relocalized;
    if (t.event == TrackingEvent::kRecovered) ++recovered;
    if (t.event == TrackingEvent::kReset) ++resets;
    const bool listed = t.event != TrackingEvent::kNone && !(uninformative && in_uninformative_run);
    if (listed) events.emplace_back(frame, std::string(event_name(t.event)));
    in_uninformative_run = uninformative;
    return listed;
  }
  std::string json() const {
    std::ostringstream j;
    j << "\"tracking_events\": {\"lost\": " << lost << ", \"relocalized\": " << relocalized
      << ", \"recovered\": " << recovered << ", \"resets\": " << resets
      << ", \"uninformative_frames\": " << uninformative_frames << ", \"events\": [";
    for (size_t i = 0; i < events.size(); ++i)
      j << (i ? ", " : "") << "{\"frame\": " << events[i].first << ", \"event\": \""
        << events[i].second << "\"}";
    j << "]}";
    return j.str();
  }
};

/// The line a tracking event gets on the terminal.
std::string event_line(const TrackedFrame& t) {
  const std::string since =
      t.earlier.empty() ? "" : " at frame " + std::to_string(t.earlier.front().index);
  switch (t.event) {
    case TrackingEvent::kLost:
      return "tracking lost (" + t.note + ")";
    case TrackingEvent::kRelocalized:
      return "relocalized" + since +
             (t.relocalization
                  ? " against keyframe " + std::to_string(t.relocalization->keyframe) + " (" +
                        std::to_string(t.relocalization->inliers) + " inliers" +
                        (t.relocalization->partner_inliers
                             ? ", " + std::to_string(t.relocalization->partner_inliers) +
                                   " of them on partner cameras"
                             : std::string()) +
                        ")"
                  : std::string());
    case TrackingEvent::kRecovered:
      return "tracking recovered by the motion model" + since;
    case TrackingEvent::kReset:
      return "lost with a young map: map reset, initializing again";
    case TrackingEvent::kNewMap:
      return "lost where no map relocalizes: new map " + std::to_string(t.map) + " started" + since;
    default:
      return t.note + ": not tracked";
  }
}

/// "A:B" (half open; either side may be empty) within [0, size).
std::pair<size_t, size_t> frame_range(const std::string& text, size_t size) {
  if (text.empty()) return {0, size};
  const auto colon = text.find(':');
  if (colon == std::string::npos)
    throw std::runtime_error("--frames: expected A:B, got '" + text + "'");
  auto parse = [&](const std::string& part, size_t fallback) -> size_t {
    if (part.empty()) return fallback;
    size_t used = 0;
    long long v = -1;
    try {
      v = std::stoll(part, &used);
    } catch (const std::exception&) {
    }
    if (v < 0 || used != part.size())
      throw std::runtime_error("--frames: '" + part + "' is not a frame number");
    return std::min(static_cast<size_t>(v), size);
  };
  const size_t a = parse(text.substr(0, colon), 0), b = parse(text.substr(colon + 1), size);
  if (a >= b) throw std::runtime_error("--frames: the range " + text + " holds no frame");
  return {a, b};
}

Settings load_settings(const RunOptions& o) {
  Settings s = o.settings.empty() ? Settings{} : read_settings(o.settings);
  if (!o.metric.empty()) {
    const auto m = residual_metric_from_name(o.metric);
    if (!m)
      throw std::runtime_error("--metric: expected ru, ra1, ra2, rt or rf, got '" + o.metric + "'");
    s.metric = *m;
  }
  if (o.rig == "cube")
    s.rig = RigKind::kCube;
  else if (o.rig == "rect100")
    s.rig = RigKind::kRectified, s.rect_fov_degrees = 100;
  else if (!o.rig.empty())
    throw std::runtime_error("--rig: expected cube or rect100, got '" + o.rig + "'");
  return s;
}

/// --cameras: "N" or "N,M[,K...]" (camera N tracked, the others its partner cameras); empty:
/// camera 0. Returns the tracked camera and the partners.
std::pair<size_t, std::vector<size_t>> parse_cameras(const std::string& text) {
  if (text.empty()) return {0, {}};
  std::vector<size_t> cameras;
  size_t at = 0;
  while (true) {
    const size_t end = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, end - at);
    if (item.empty() || item.size() > 6 ||
        item.find_first_not_of("0123456789") != std::string::npos)
      throw std::runtime_error(
          "--cameras: expected N (one camera) or N,M[,K...] (camera N with the others as its "
          "partner cameras), got '" +
          text + "'");
    cameras.push_back(std::stoul(item));
    if (end == text.size()) break;
    at = end + 1;
  }
  return {cameras.front(), std::vector<size_t>(cameras.begin() + 1, cameras.end())};
}

std::unique_ptr<FrameSource> open_source(const RunOptions& o, const Settings& s) {
  const int given = !o.dataset.empty() + !o.images.empty() + !o.video.empty();
  if (given != 1) throw std::runtime_error("give one of --dataset, --images or --video");
  if (!o.dataset.empty() && cubemap_slam::RigDataset::has_layout(o.dataset)) {
    std::string description;
    std::vector<std::string> warnings;
    const auto [camera, partners] = parse_cameras(o.cameras);
    auto source =
        open_rig_dataset_source(o.dataset, camera, o.calib, &description, &warnings, partners);
    std::cout << "run: " << o.dataset << ": " << description << "\n";
    for (const std::string& w : warnings) std::cout << "run: warning: " << w << "\n";
    return source;
  }
  if (!o.cameras.empty() && o.cameras != "0")
    throw std::runtime_error("--cameras " + o.cameras +
                             ": only a rig dataset (mav0/camN/) has more than one camera");
  if (!o.dataset.empty()) return open_dataset_source(o.dataset);
  const std::string calib = !o.calib.empty() ? o.calib : s.camera_file;
  if (calib.empty()) throw std::runtime_error("--images and --video need --calib (or Camera.file)");
  // The field of view is settled once, in camera_with_lens_fov.
  const cubemap::CameraModel camera = load_camera_file(calib);
  if (!o.images.empty()) return open_image_folder_source(o.images, o.timestamps, o.fps, camera);
  return open_video_source(o.video, o.fps, camera);
}

// Frames decoded and prepared ahead of tracking.
constexpr size_t kFramesAhead = 2;

struct LoadedFrame {
  double timestamp = 0.0;
  double decode_s = 0.0;
  std::string format;                     ///< what the file held ("8-bit gray", ...)
  cv::Mat image;                          ///< the frame (for the viewer)
  std::optional<PreparedFrame> prepared;  ///< empty: the frame is skipped, `error` says why
  std::string error;
  bool end_of_stream = false;  ///< the source ended before this frame: so does the run
};

LoadedFrame load_and_prepare(FrameSource& source, const SlamSystem& system, size_t index) {
  LoadedFrame frame;
  frame.timestamp = source.timestamp(index);
  try {
    const auto start = std::chrono::steady_clock::now();
    const GrayImage image = source.load(index);
    frame.decode_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    frame.format = image.format;
    frame.image = image.image;
    if (system.num_partners() > 0)
      frame.prepared = system.prepare(image.image, source.load_partners(index));
    else
      frame.prepared = system.prepare(image.image);
  } catch (const EndOfStream& e) {
    frame.end_of_stream = true;
    frame.error = e.what();
  } catch (const std::exception& e) {
    frame.prepared.reset();
    frame.error = e.what();
  }
  return frame;
}

// Lit frames looked at to find the lens circle, and how far into the sequence to look for
// them (a covered lens at the start gives dark frames, which say nothing of the circle).
constexpr size_t kFieldOfViewFrames = 10;
constexpr size_t kFieldOfViewSearch = 300;

/// The camera with the lens' field of view: --fov, else Camera.fov, else the camera file's,
/// else, for a file that has none (OCamCalib, Kalibr, basalt, ORB-SLAM3...: where the model
/// reaches in the image corners is no lens' edge), the lens circle detected on the first lit
/// frames. Returns the
/// camera and how its field of view was chosen, for the run's first line.
std::pair<cubemap::CameraModel, std::string> camera_with_lens_fov(
    const cubemap::CameraModel& camera, double requested, const std::string& requested_by,
    FrameSource& source, size_t first, size_t last) {
  if (requested > 0.0) {
    try {
      return {cubemap::with_fov_degrees(camera, requested), "from " + requested_by};
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error("field of view " + requested_by + ": " + e.what());
    }
  }
  if (!cubemap::fov_from_image_extent(camera)) return {camera, "from the camera file"};
  std::vector<cv::Mat> frames;
  const cubemap::LensFieldOfViewOptions detection;
  for (size_t i = first;
       i < last && i < first + kFieldOfViewSearch && frames.size() < kFieldOfViewFrames; ++i) {
    try {
      const cv::Mat frame = source.load(i).image;
      // Lit: a tenth of its pixels above the dark level.
      if (static_cast<size_t>(cv::countNonZero(frame > detection.dark_level)) > frame.total() / 10)
        frames.push_back(frame);
    } catch (const std::exception&) {
      // An unreadable frame is reported when the run reaches it.
    }
  }
  if (const auto fov = cubemap::detect_lens_field_of_view(camera, frames, detection)) {
    return {cubemap::with_fov_degrees(camera, *fov),
            "detected from the lens circle in " + std::to_string(frames.size()) + " frames"};
  }
  return {camera, "from the image corners: no lens circle in the first lit frames"};
}

std::string progress_detail(const FrameRecord& f, const SlamSystem& system, const EventLog& events,
                            size_t loops) {
  char text[200];
  std::snprintf(text, sizeof(text),
                "%-15s %4zu pts  %3zu KFs  %6zu MPs  %5.1f ms  lost %zu reloc %zu reset %zu "
                "loops %zu maps %zu",
                f.state.c_str(), f.tracked_points, system.map().num_keyframes(),
                system.map().num_map_points(), 1e3 * (f.decode_s + f.timing.total()), events.lost,
                events.relocalized, events.resets, loops, system.maps().size());
  return text;
}

/// Fills the system from --load-map; errors name the file.
void load_map_into(SlamSystem& system, const std::string& path) {
  const auto start = std::chrono::steady_clock::now();
  SavedMap saved = read_map_file(path);
  const size_t keyframes = saved.map.keyframes.size(), points = saved.map.points.size();
  try {
    system.load_map(std::move(saved));
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  std::printf("run: map %s: %zu keyframes, %zu map points, loaded in %.0f ms\n", path.c_str(),
              keyframes, points, milliseconds_since(start));
}

/// Writes --save-map (atomically: a failed write leaves no half file).
void save_map_of(const SlamSystem& system, const std::string& path) {
  const auto start = std::chrono::steady_clock::now();
  const SavedMap saved = system.saved_map();
  const std::string bytes = serialize_map(saved);
  write_file_atomically(path, bytes);
  std::printf("run: map saved to %s: %zu keyframes, %zu map points, %.1f MB in %.0f ms\n",
              path.c_str(), saved.map.keyframes.size(), saved.map.points.size(),
              static_cast<double>(bytes.size()) / 1e6, milliseconds_since(start));
}

ViewerFrame viewer_frame(const FrameRecord& record, const FrameReport& report, cv::Mat image) {
  ViewerFrame v;
  v.index = record.index;
  v.fisheye = std::move(image);
  v.state = record.state;
  v.frame_ms = 1e3 * (record.decode_s + record.timing.total());
  v.tracked_points = record.tracked_points;
  if (report.tracked.cam_from_world)
    v.centre = report.tracked.cam_from_world->inverse().translation;
  const std::vector<uint8_t>& states = report.tracked.keypoint_states;
  if (report.features) {
    const auto& keypoints = report.features->keypoints();
    v.keypoints.reserve(keypoints.size());
    for (size_t i = 0; i < keypoints.size(); ++i) {
      v.keypoints.push_back({keypoints[i].face, static_cast<float>(keypoints[i].pixel.x()),
                             static_cast<float>(keypoints[i].pixel.y()),
                             i < states.size() ? states[i] : kKeypointFree});
    }
  }
  return v;
}

void run_slam(const RunOptions& o) {
  if (o.localize && o.load_map.empty()) throw std::runtime_error("--localize needs --load-map");
  if (!o.load_map.empty() && o.no_relocalization)
    throw std::runtime_error("--load-map needs the vocabulary: drop --no-relocalization");
  const Settings settings = load_settings(o);
  std::unique_ptr<FrameSource> source = open_source(o, settings);
  cubemap::CameraModel camera = source->camera();
  if (!settings.camera_file.empty() && !o.dataset.empty())
    camera = load_camera_file(settings.camera_file);
  if (source->size() == 0) throw std::runtime_error("the sequence holds no frames");
  // Not a structured binding: a lambda below captures first, which C++17 does not allow.
  const std::pair<size_t, size_t> range = frame_range(o.frames, source->size());
  const size_t first = range.first, last = range.second;
  std::string fov_source;
  std::tie(camera, fov_source) =
      camera_with_lens_fov(camera, o.fov > 0.0 ? o.fov : settings.camera_fov_degrees,
                           o.fov > 0.0 ? "--fov" : "Camera.fov", *source, first, last);
  ensure_directory(o.out);
  SystemOptions system_opts = system_options(settings, !o.no_mapping_thread);
  system_opts.vocabulary = load_vocabulary(o);
  if (o.no_loop_closing) system_opts.loop_closing.enabled = false;
  if (o.no_atlas) system_opts.tracking.atlas = false;
  // A live camera does not wait for mapping; a recording does when the map runs out.
  system_opts.tracking.wait_for_mapping = !o.realtime;
  system_opts.localization_only = o.localize;
  if (o.track_partners)
    system_opts.tracking.partner_tracking_below = std::numeric_limits<size_t>::max();
  for (const FrameSource::Partner& partner : source->partners())
    system_opts.partners.push_back({partner.camera, partner.partner_from_cam});
  SlamSystem system(camera, settings, system_opts);
  if (!o.load_map.empty()) load_map_into(system, o.load_map);
  char fov_text[32];
  std::snprintf(fov_text, sizeof(fov_text), "%.1f", cubemap::fov_degrees(camera));
  std::cout << "run: frames " << first << ":" << last << ", camera " << cubemap::model_name(camera)
            << " " << cubemap::image_size(camera).x() << "x" << cubemap::image_size(camera).y()
            << ", field of view " << fov_text << " deg (" << fov_source << "), rig "
            << (settings.rig == RigKind::kCube ? "cube" : "rect100") << " ("
            << system.rig().active_faces().size() << " faces of "
            << system.rig().faces().front().width << " px"
            << (system.num_partners() > 0
                    ? "; with the partners' faces " + std::to_string(system.cube_directions()) +
                          " of the 6 cube directions"
                    : std::string())
            << "), metric " << residual_metric_name(settings.metric) << ", mapping "
            << (o.localize            ? "off (localization)"
                : o.no_mapping_thread ? "in the tracking thread"
                                      : "thread")
            << ", loop closing " << (system.loop_closing() ? "on" : "off") << std::endl;

  // The viewer draws in its own thread; without a display it says so and the run goes on.
  std::unique_ptr<LiveViewer> viewer =
      o.viewer ? LiveViewer::open(camera, system.rig(), system.map()) : nullptr;
  double viewer_ms = 0.0;  // the tracking thread's share of the viewer: handing frames over
  size_t viewer_frames = 0;
  g_interrupted = 0;
  const auto previous_handler = std::signal(SIGINT, on_interrupt);
  std::vector<FrameRecord> records;
  Progress progress("run", last - first);
  std::string failure;
  EventLog events;
  size_t loops_reported = 0, merges_reported = 0;
  // A loop that closed since the last frame gets a line of its own.
  const auto report_loops = [&]() {
    const LoopClosingStats l = system.loop_closing_stats();
    for (; loops_reported < l.loops.size(); ++loops_reported) {
      const ClosedLoop& c = l.loops[loops_reported];
      progress.finish();
      std::cerr << "run: loop closed: keyframe " << c.keyframe << " (frame " << c.frame_index
                << ") with keyframe " << c.loop_keyframe << " (frame " << c.loop_frame_index
                << "), " << c.inliers << " points, "
                << (c.rigid ? "SE(3)" : "scale " + std::to_string(c.scale)) << std::endl;
    }
    for (; merges_reported < l.merges.size(); ++merges_reported) {
      const MergedMaps& m = l.merges[merges_reported];
      progress.finish();
      std::cerr << "run: maps merged: map " << m.moved << " (" << m.moved_keyframes
                << " keyframes) into map " << m.into << " at frame " << m.frame_index
                << " (the place of frame " << m.other_frame_index << "), " << m.inliers
                << " points, " << (m.rigid ? "SE(3)" : "scale " + std::to_string(m.scale))
                << std::endl;
      // The frames of the moved map are the other's now.
      for (FrameRecord& r : records)
        if (r.map == m.moved) r.map = m.into;
    }
  };
  try {
    // Decoding and the front end (remap, features) of the next frames run on a worker while
    // this thread tracks: frames arrive in order, what each holds does not depend on timing.
    OrderedPrefetcher<LoadedFrame> frames(
        last - first, [&](size_t n) { return load_and_prepare(*source, system, first + n); },
        kFramesAhead);
    auto previous_done = std::chrono::steady_clock::now();
    auto paced_start = previous_done;
    const double first_timestamp = source->timestamp(first);
    double previous_cpu = process_cpu_seconds();
    std::optional<double> last_timestamp;  // of the last frame handed to tracking
    std::string first_format;
    for (size_t i = first; i < last && !g_interrupted; ++i) {
      LoadedFrame loaded = *frames.next();
      if (loaded.end_of_stream) {
        progress.finish();
        std::cerr << "run: warning: " << loaded.error << ": the run ends at frame " << i
                  << std::endl;
        break;
      }
      std::optional<std::chrono::steady_clock::time_point> arrival;
      if (o.realtime) {
        // A live camera: frame i arrives (t_i - t_first) after the first one.
        if (i == first) paced_start = std::chrono::steady_clock::now();
        arrival =
            paced_start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>(loaded.timestamp - first_timestamp));
        std::this_thread::sleep_until(*arrival);
      }
      FrameRecord record;
      record.index = i;
      record.timestamp = loaded.timestamp;
      record.decode_s = loaded.decode_s;
      if (loaded.prepared && last_timestamp && !(loaded.timestamp > *last_timestamp)) {
        char text[160];
        std::snprintf(text, sizeof(text),
                      "its timestamp %.6f s is not after the previous frame's (%.6f s)",
                      loaded.timestamp, *last_timestamp);
        loaded.prepared.reset();
        loaded.error = text;
      }
      if (!loaded.prepared) {
        progress.finish();
        std::cerr << "run: warning: skipping frame " << i << ": " << loaded.error << std::endl;
        record.state = "skipped";
        records.push_back(record);
        continue;
      }
      last_timestamp = loaded.timestamp;
      if (first_format.empty()) {
        first_format = loaded.format;
        if (first_format != "8-bit gray")
          std::cerr << "run: note: frames are " << first_format << ": read as 8-bit gray"
                    << std::endl;
      } else if (loaded.format != first_format) {
        progress.finish();
        std::cerr << "run: warning: frame " << i << " is " << loaded.format << " in a sequence of "
                  << first_format << ": read as 8-bit gray" << std::endl;
      }
      const FrameReport report = system.track(std::move(*loaded.prepared), i, record.timestamp);
      record.state = std::string(state_name(report.tracked.state));
      const bool worth_a_line = events.add(i, report.tracked);
      if (report.tracked.event == TrackingEvent::kReset) {
        // Their map is gone: the frames tracked in it have no pose any more.
        const std::vector<MapId> maps = system.maps();
        for (FrameRecord& r : records)
          if (r.state == "ok" && std::find(maps.begin(), maps.end(), r.map) == maps.end())
            r.state = "discarded";
      }
      record.event = std::string(event_name(report.tracked.event));
      if (report.tracked.state != TrackingState::kOk) record.note = report.tracked.note;
      if (worth_a_line) {
        // Losing, regaining and resetting are worth a line of their own.
        progress.finish();
        std::cerr << "run: frame " << i << ": " << event_line(report.tracked) << std::endl;
      }
      record.tracked_points = report.tracked.tracked_points;
      record.keypoints = report.keypoints;
      record.keyframe = report.tracked.new_keyframe.has_value();
      record.map = report.tracked.map;
      record.timing = report.timing;
      const auto done = std::chrono::steady_clock::now();
      if (arrival) record.lag_s = std::chrono::duration<double>(done - *arrival).count();
      record.wall_s = std::chrono::duration<double>(done - previous_done).count();
      previous_done = done;
      const double cpu = process_cpu_seconds();
      record.cpu_s = cpu - previous_cpu;
      previous_cpu = cpu;
      record.rss_mb = resident_mb();
      records.push_back(record);
      for (const TrackedFrame& earlier : report.tracked.earlier) {
        // Frames that got their pose when the initialization succeeded.
        for (FrameRecord& r : records) {
          if (r.index != earlier.index) continue;
          r.state = std::string(state_name(earlier.state));
          r.tracked_points = earlier.tracked_points;
          r.keyframe = earlier.new_keyframe.has_value();
          r.map = earlier.map;
        }
      }
      report_loops();
      progress.update(i + 1 - first, progress_detail(record, system, events, loops_reported));
      if (viewer) {
        const auto handing = std::chrono::steady_clock::now();
        viewer->publish(viewer_frame(record, report, loaded.image));
        viewer_ms += milliseconds_since(handing);
        ++viewer_frames;
        viewer->wait_while_paused();
        if (viewer->quit_requested()) g_interrupted = 1;  // as Ctrl-C: the outputs are written
      }
      if (o.write_every > 0 && records.size() % o.write_every == 0)
        write_run_outputs(o.out, system, records, events.json());
    }
    if (system.final_bundle_adjustment()) {
      progress.finish();
      std::cerr << "run: mapping's last keyframes, then a global BA of the whole map" << std::endl;
    }
    system.finish();
    report_loops();
    if (const FinalBundleStats f = system.final_bundle_stats(); f.ran) {
      std::fprintf(stderr, "run: final BA: %zu keyframes, %zu points, %d iterations, %.0f ms%s\n",
                   f.keyframes, f.points, f.iterations, 1e3 * f.seconds,
                   f.success ? "" : " (failed: the map is kept as it was)");
    }
  } catch (const std::exception& e) {
    failure = e.what();
  }
  std::signal(SIGINT, previous_handler);
  progress.finish();
  if (g_interrupted) std::cerr << "run: interrupted; writing what was done" << std::endl;
  if (viewer && viewer_frames > 0) {
    std::printf("run: viewer: %.3f ms per frame on the tracking thread (drawing has its own)\n",
                viewer_ms / viewer_frames);
  }
  viewer.reset();  // the window closes

  std::string extra = events.json();
  const Trajectory estimate = system.trajectory();
  std::optional<TrajectoryEvaluation> evaluation;
  if (const auto gt = source->groundtruth(); gt && failure.empty() && estimate.size() >= 3) {
    try {
      evaluation = evaluate_trajectory(estimate, *gt);
      write_file_atomically(o.out + "/evaluation.json", evaluation_to_json(*evaluation));
      write_image_atomically(o.out + "/trajectory.png",
                             plot_trajectories(estimate, *gt, *evaluation));
      std::ostringstream e;
      e.precision(6);
      e << "\"evaluation\": {\"ate_rmse_m\": " << evaluation->ate_rmse
        << ", \"ate_rmse_percent_of_path\": " << evaluation->ate_rmse_percent_of_path
        << ", \"path_length_m\": " << evaluation->path_length
        << ", \"matched_poses\": " << evaluation->matched << "}";
      // What tracking estimated on the way, before loop closing corrected it.
      const TrajectoryEvaluation online = evaluate_trajectory(system.online_trajectory(), *gt);
      e << ", \"evaluation_online\": {\"ate_rmse_m\": " << online.ate_rmse
        << ", \"ate_rmse_percent_of_path\": " << online.ate_rmse_percent_of_path << "}";
      // The final map before its global BA: what the BA changed.
      if (const Trajectory& before = system.trajectory_before_final_bundle(); before.size() >= 3) {
        const TrajectoryEvaluation b = evaluate_trajectory(before, *gt);
        e << ", \"evaluation_before_final_bundle\": {\"ate_rmse_m\": " << b.ate_rmse
          << ", \"ate_rmse_percent_of_path\": " << b.ate_rmse_percent_of_path << "}";
      }
      extra += ", " + e.str();
    } catch (const std::invalid_argument& e) {
      std::cerr << "run: warning: no evaluation: " << e.what() << std::endl;
    }
  }
  write_run_outputs(o.out, system, records, extra);
  if (const auto gt = source->groundtruth())
    write_tum_trajectory(o.out + "/groundtruth.txt", *gt);  // for the report
  if (!o.no_report) {
    try {
      write_run_report(o.out, "");
    } catch (const std::exception& e) {
      std::cerr << "run: warning: no report.html: " << e.what() << std::endl;
    }
  }
  if (!o.save_map.empty()) save_map_of(system, o.save_map);
  if (!failure.empty())
    throw std::runtime_error(failure + " (outputs of the frames done are in " + o.out + ")");

  size_t tracked = 0;
  for (const FrameRecord& r : records) tracked += r.state == "ok";
  std::printf("run: tracked %zu of %zu frames (%.1f %%), %zu keyframes, %zu map points\n", tracked,
              records.size(), records.empty() ? 0.0 : 100.0 * tracked / records.size(),
              system.map().num_keyframes(), system.map().num_map_points());
  std::printf(
      "run: lost %zu times, relocalized %zu, recovered %zu, reset %zu, %zu uninformative frames\n",
      events.lost, events.relocalized, events.recovered, events.resets,
      events.uninformative_frames);
  if (const std::vector<MapId> maps = system.maps(); maps.size() > 1) {
    const MapId main = system.main_map();
    std::string others;
    for (const MapId m : maps) {
      if (m == main) continue;
      others += ", map " + std::to_string(m) + " " + std::to_string(tracked_in_map(records, m)) +
                " (trajectory_map" + std::to_string(m) + ".txt)";
    }
    std::printf("run: %zu maps: frames tracked in the main map %zu (trajectory.txt)%s\n",
                maps.size(), tracked_in_map(records, main), others.c_str());
  }
  if (evaluation) {
    std::printf("run: ATE RMSE %.4f m (%.3f %% of %.2f m path) over %zu poses\n",
                evaluation->ate_rmse, evaluation->ate_rmse_percent_of_path, evaluation->path_length,
                evaluation->matched);
  }
  if (const std::optional<RealtimeLag> lag = realtime_lag(records)) {
    std::printf(
        "run: realtime: tracking finished frames %.1f ms after their arrival (median; p95 %.1f, "
        "largest %.1f; first quarter %.1f, last %.1f), %zu of %zu later than a frame period "
        "(%.1f ms)\n",
        1e3 * lag->median, 1e3 * lag->p95, 1e3 * lag->largest, 1e3 * lag->first_quarter_mean,
        1e3 * lag->last_quarter_mean, lag->later_than_a_period, lag->frames,
        1e3 * lag->frame_period);
  }
  if (system.loop_closing()) {
    const LoopClosingStats l = system.loop_closing_stats();
    std::printf("run: loops detected %zu, closed %zu, rejected %zu; global BAs %zu\n", l.detected,
                l.accepted, l.rejected, l.global_bundle_adjustments);
  }
  std::printf(
      "run: wrote trajectory.txt, trajectory_online.txt, keyframes.txt, map.ply, stats.json%s%s "
      "to %s\n",
      evaluation ? ", evaluation.json, trajectory.png" : "", o.no_report ? "" : ", report.html",
      o.out.c_str());
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto o = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "Monocular cubemap SLAM on a fisheye sequence");
  cmd->add_option("--dataset", o->dataset,
                  "Dataset folder: calib_results.txt (or camera.yaml / camera.json), images.txt, "
                  "images, [groundtruth.txt]; or a rig's in the EuRoC / TUM-VI layout (mav0/camN/"
                  "data.csv, camchain.yaml, dso/camchain.yaml or rig.yaml, or --calib)");
  cmd->add_option("--cameras", o->cameras,
                  "The cameras of a rig dataset to run on: N, monocular (default 0: "
                  "trajectory.txt holds its poses); N,M[,K...], camera N tracked with the others "
                  "as its partner cameras (a stereo pair, or cameras whose views overlap N's: "
                  "each map starts from one stereo frame, metric, and keyframes get the "
                  "partners' keyframes)");
  cmd->add_flag("--track-partners", o->track_partners,
                "With partner cameras: every frame is tracked on their faces too, not only "
                "camera N's (their features described for every frame; docs/results.md has "
                "what it gains and costs)");
  cmd->add_option("--images", o->images, "Image folder (name order), with --timestamps or --fps");
  cmd->add_option("--timestamps", o->timestamps, "One timestamp (s) per image, for --images");
  cmd->add_option("--video", o->video, "Video file (frame i at i / fps)");
  cmd->add_option("--fps", o->fps, "Frame rate for --images / --video")
      ->check(CLI::Range(0.0, 1000.0));
  cmd->add_option("--calib", o->calib,
                  "Camera for --images / --video: any calibration file (OCamCalib, Kalibr, basalt, "
                  "ORB-SLAM3, OpenCV, stella_vslam, CubemapSLAM YAML); the rig's for a rig "
                  "dataset");
  cmd->add_option("--settings", o->settings, "Settings file (docs/settings.md)");
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--metric", o->metric, "Optimisation error: ru (default), ra1, ra2, rt, rf");
  cmd->add_option("--rig", o->rig, "cube (default) or rect100 (one 100-degree pinhole view)");
  cmd->add_option("--fov", o->fov,
                  "The lens' full field of view in degrees (default: Camera.fov, the camera "
                  "file's, or the lens circle detected on the first frames)")
      ->check(CLI::Range(1.0, 360.0));
  cmd->add_option("--frames", o->frames, "Frame range A:B (half open, either side optional)");
  cmd->add_flag("--no-mapping-thread", o->no_mapping_thread,
                "Run local mapping inside the tracking loop (deterministic results)");
  cmd->add_option(
      "--vocab", o->vocab,
      "ORB vocabulary (ours or DBoW2 text such as ORBvoc.txt); default: the built-in one");
  cmd->add_flag("--no-relocalization", o->no_relocalization,
                "No vocabulary, no keyframe database: a lost track recovers only through the "
                "reference keyframe");
  cmd->add_flag("--realtime", o->realtime,
                "Track frames at the pace of their timestamps, as a live camera delivers them "
                "and never wait for mapping (default: as fast as the system goes, and tracking "
                "waits for mapping when its map runs out)");
  cmd->add_flag("--no-loop-closing", o->no_loop_closing,
                "No loop closing thread (LoopClosing.enabled: false)");
  cmd->add_flag("--no-atlas", o->no_atlas,
                "One map: a track lost where nothing relocalizes waits for a mapped place, and "
                "a young map lost is reset (Atlas.enabled: false)");
  cmd->add_option("--save-map", o->save_map,
                  "Write the final map to this file (also after Ctrl-C or an error)");
  cmd->add_option("--load-map", o->load_map,
                  "Start from a map saved by --save-map (same camera, rig and vocabulary); the "
                  "first frames relocalize in it");
  cmd->add_flag("--localize", o->localize,
                "With --load-map: track in the loaded map without changing it (no keyframes, no "
                "mapping, no loop closing; a lost track relocalizes)");
  cmd->add_flag("--viewer", o->viewer,
                "A live window: the cube cross with the frame's features, the map from above, "
                "the tracking state (space: pause, s: step, q: quit and write the outputs)");
  cmd->add_flag("--no-report", o->no_report,
                "Do not write report.html (cubemap_slam report RUN_DIR writes it later)");
  cmd->add_option("--write-every", o->write_every,
                  "Rewrite the outputs every N frames (0: only at the end)")
      ->check(CLI::Range(0, 1000000))
      ->capture_default_str();
  cmd->footer(
      "Writes trajectory.txt (TUM, every tracked frame, after the last loop correction and "
      "global BA), trajectory_online.txt (as tracked), keyframes.txt, map.ply, stats.json, "
      "and with a ground truth evaluation.json and trajectory.png. Ctrl-C stops and writes "
      "what was done.");
  cmd->callback([o]() { run_slam(*o); });
}

}  // namespace cubemap_cli
