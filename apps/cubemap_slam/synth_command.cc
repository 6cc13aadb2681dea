#include "synth_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>

#include "camera_loading.h"
#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/io/dataset.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"
#include "image_files.h"
#include "progress.h"

namespace cubemap_cli {
namespace fs = std::filesystem;
using namespace cubemap_slam;

namespace {

constexpr int kListRewriteEvery = 25;  // frames between rewrites of images.txt / groundtruth

struct SynthOptions {
  std::string scenario = "room";
  int frames = 0;  // 0: the scenario's length
  double fps = 30.0;
  unsigned seed = 1;
  int walk = 1;
  std::string calib;
  double fov_degrees = 0.0;
  std::string size;
  std::string out;
  synth::RenderOptions render;
  double exposure_variation = 0.0;
  bool no_photos = false;
  // Faults for relocalization tests, frame ranges "A:B" (half open).
  std::vector<std::string> drop, cover, kidnap;
  std::string kidnap_scenario;
  std::string teleport;  // "A:T": from frame A on, the camera goes on from path time T
};

struct FrameRange {
  int first = 0, last = 0;
  bool contains(int i) const { return i >= first && i < last; }
};

std::vector<FrameRange> parse_ranges(const std::vector<std::string>& texts, const char* flag) {
  std::vector<FrameRange> ranges;
  for (const std::string& t : texts) {
    FrameRange r;
    char extra = 0;
    if (std::sscanf(t.c_str(), "%d:%d%c", &r.first, &r.last, &extra) != 2 || r.first < 0 ||
        r.last <= r.first) {
      throw std::runtime_error(std::string(flag) + ": expected A:B with 0 <= A < B, got '" + t +
                               "'");
    }
    ranges.push_back(r);
  }
  return ranges;
}

bool in_any(const std::vector<FrameRange>& ranges, int i) {
  for (const FrameRange& r : ranges)
    if (r.contains(i)) return true;
  return false;
}

// The camera moved by dv pixels down in its image (the centre of the model's image).
cubemap::CameraModel shifted_down(const cubemap::CameraModel& camera, double dv) {
  if (const auto* ocam = std::get_if<cubemap::OcamModel>(&camera)) {
    cubemap::OcamParams params = ocam->params();
    params.center.y() += dv;
    return cubemap::OcamModel(params);
  }
  cubemap::CameraModel result = camera;
  std::visit(
      [&](auto& m) {
        if constexpr (!std::is_same_v<std::decay_t<decltype(m)>, cubemap::OcamModel>) m.cy += dv;
      },
      result);
  return result;
}

cubemap::CameraModel synth_camera(const SynthOptions& o) {
  const cubemap::CameraModel camera = o.calib.empty()
                                          ? cubemap::CameraModel(cubemap::lafida_cam0_camera())
                                          : load_camera_file(o.calib, o.fov_degrees);
  if (o.size.empty()) return camera;
  int width = 0, height = 0;
  char extra = 0;
  if (std::sscanf(o.size.c_str(), "%dx%d%c", &width, &height, &extra) != 2 || width < 16 ||
      height < 16 || width > 8192 || height > 8192) {
    throw std::runtime_error("--size: expected WIDTHxHEIGHT, e.g. 754x480, got '" + o.size + "'");
  }
  const Eigen::Vector2i size = cubemap::image_size(camera);
  const double scale = static_cast<double>(width) / size.x();
  // Crop or pad about the centre.
  return shifted_down(cubemap::scaled(camera, scale, width, height),
                      0.5 * (height - size.y() * scale));
}

synth::Scenario make_scenario_or_fail(synth::ScenarioKind kind, const SynthOptions& o) {
  try {
    return synth::make_scenario(kind, o.seed, !o.no_photos, o.walk);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(std::string("--walk: ") + e.what());
  }
}

void run_synth(const SynthOptions& o) {
  const auto kind = synth::scenario_from_name(o.scenario);
  if (!kind) throw std::runtime_error("--scenario: unknown scenario '" + o.scenario + "'");
  const cubemap::CameraModel camera = synth_camera(o);
  const synth::Scenario scenario = make_scenario_or_fail(*kind, o);
  const int frames =
      o.frames > 0 ? o.frames : static_cast<int>(std::floor(scenario.duration_s * o.fps));
  if (!scenario.loops && (frames - 1) / o.fps > scenario.duration_s + 1e-9) {
    throw std::runtime_error("--frames: scenario '" + o.scenario + "' lasts " +
                             std::to_string(scenario.duration_s) + " s, " + std::to_string(frames) +
                             " frames at " + std::to_string(o.fps) + " fps do not fit");
  }
  const std::vector<FrameRange> drop = parse_ranges(o.drop, "--drop");
  const std::vector<FrameRange> cover = parse_ranges(o.cover, "--cover");
  const std::vector<FrameRange> kidnap = parse_ranges(o.kidnap, "--kidnap");
  std::optional<synth::Scenario> elsewhere;
  if (!kidnap.empty()) {
    const std::string other =
        !o.kidnap_scenario.empty()
            ? o.kidnap_scenario
            : (*kind == synth::ScenarioKind::kRoom ? "block_forward" : "room");
    const auto other_kind = synth::scenario_from_name(other);
    if (!other_kind)
      throw std::runtime_error("--kidnap-scenario: unknown scenario '" + other + "'");
    elsewhere = synth::make_scenario(*other_kind, o.seed + 7, !o.no_photos);
  }
  int teleport_frame = -1;
  double teleport_time = 0.0;
  if (!o.teleport.empty()) {
    char extra = 0;
    if (std::sscanf(o.teleport.c_str(), "%d:%lf%c", &teleport_frame, &teleport_time, &extra) != 2 ||
        teleport_frame < 0 || teleport_time < 0.0) {
      throw std::runtime_error("--teleport: expected FRAME:TIME (frame >= 0, time >= 0 s), got '" +
                               o.teleport + "'");
    }
  }
  // The time along the path of frame i (after a teleport, the path goes on from elsewhere).
  const auto path_time = [&](int i) {
    const double t = i / o.fps;
    return teleport_frame >= 0 && i >= teleport_frame ? teleport_time + (i - teleport_frame) / o.fps
                                                      : t;
  };
  const fs::path out(o.out);
  ensure_directory(out / "images");
  const synth::FisheyeRenderer renderer(camera, o.render);
  std::cout << "synth: scenario " << o.scenario << ", " << frames << " frames at " << o.fps
            << " fps, camera " << cubemap::model_name(camera) << " "
            << cubemap::image_size(camera).x() << "x" << cubemap::image_size(camera).y() << " ("
            << cubemap::fov_degrees(camera) << " deg), " << scenario.scene->quads.size()
            << " surfaces, " << scenario.scene->textures.size() << " textures" << std::endl;

  std::vector<DatasetFrame> listed;
  Trajectory groundtruth;
  const auto path = scenario.path;
  const auto pose_at = [path](double t) { return path->world_from_cam(t); };
  Progress progress("synth", static_cast<size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    const double t = i / o.fps;
    if (in_any(drop, i)) {
      progress.update(static_cast<size_t>(i + 1));
      continue;  // a gap in the stream: neither image nor ground truth
    }
    const float gain =
        static_cast<float>(1.0 + o.exposure_variation * std::sin(2 * M_PI * t / 7.0));
    // Another walk through the same scene gets its own noise.
    const uint64_t noise_seed = o.seed * 100000ull + i + 50000ull * (o.walk - 1);
    cv::Mat frame;
    if (in_any(cover, i)) {
      frame = synth::covered_lens_frame(camera, std::max(o.render.noise_sigma, 1.0), noise_seed);
    } else if (in_any(kidnap, i)) {
      const auto other_path = elsewhere->path;
      const double u = std::fmod(t, elsewhere->duration_s);
      frame = renderer.render(
          *elsewhere->scene, [other_path](double x) { return other_path->world_from_cam(x); }, u,
          gain, noise_seed);
    } else {
      // The renderer's time drives the path and the scene's moving objects alike.
      const double shift = t - path_time(i);
      frame = renderer.render(
          *scenario.scene, [&](double x) { return pose_at(x - shift); }, t, gain, noise_seed);
    }
    char name[32];
    std::snprintf(name, sizeof(name), "images/%06d.png", i);
    write_image_atomically(out / name, frame);
    listed.push_back({t, name, 0});
    // Frames of another scene have no pose in this one.
    if (!in_any(kidnap, i)) groundtruth.push_back({t, pose_at(path_time(i))});
    // Keep the folder a valid (shorter) dataset should the run stop here.
    if ((i + 1) % kListRewriteEvery == 0) {
      write_dataset_files(out.string(), camera, listed, &groundtruth);
    }
    progress.update(static_cast<size_t>(i + 1));
  }
  progress.finish();
  if (listed.empty()) throw std::runtime_error("--drop: every frame was dropped");
  write_dataset_files(out.string(), camera, listed, &groundtruth);
  std::cout << "synth: wrote " << listed.size() << " of " << frames
            << " frames, images.txt, groundtruth.txt and "
            << fs::path(dataset_camera_file(out.string())).filename().string() << " to "
            << out.string() << std::endl;
}

}  // namespace

void add_synth_command(CLI::App& app) {
  auto o = std::make_shared<SynthOptions>();
  CLI::App* cmd =
      app.add_subcommand("synth", "Render a synthetic fisheye sequence with ground truth");
  std::string scenarios;
  for (auto kind : synth::all_scenarios()) {
    scenarios += (scenarios.empty() ? "" : ", ") + std::string(synth::scenario_name(kind));
  }
  cmd->add_option("--scenario", o->scenario, "One of: " + scenarios)->capture_default_str();
  cmd->add_option("--frames", o->frames, "Number of frames (default: the scenario's length)")
      ->check(CLI::Range(1, 1000000));
  cmd->add_option("--fps", o->fps, "Frame rate")
      ->check(CLI::Range(1.0, 1000.0))
      ->capture_default_str();
  cmd->add_option("--seed", o->seed, "Seed of textures, layout and noise")->capture_default_str();
  cmd->add_option("--walk", o->walk,
                  "Camera path: 1 (the scenario's); the rooms have a second walk, 2, through "
                  "the same room (to localize in a map of the first)")
      ->capture_default_str();
  cmd->add_option("--calib", o->calib,
                  "Camera: any calibration file (OCamCalib, Kalibr, basalt, ORB-SLAM3, OpenCV, "
                  "stella_vslam, CubemapSLAM YAML); default: built-in Lafida cam0");
  cmd->add_option("--fov", o->fov_degrees,
                  "Full field of view of --calib's camera in degrees (default: the file's)")
      ->check(CLI::Range(1.0, 360.0));
  cmd->add_option("--size", o->size, "Image size WIDTHxHEIGHT: the camera scaled to this width");
  cmd->add_option("--supersampling", o->render.supersampling, "n x n rays per pixel")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd->add_option("--noise", o->render.noise_sigma, "Sensor noise sigma, gray levels")
      ->check(CLI::Range(0.0, 50.0))
      ->capture_default_str();
  cmd->add_option("--vignetting", o->render.vignetting, "Brightness lost at the FoV edge")
      ->check(CLI::Range(0.0, 0.95))
      ->capture_default_str();
  cmd->add_option("--motion-blur", o->render.motion_blur_samples,
                  "Poses averaged over the exposure (1: none)")
      ->check(CLI::Range(1, 32));
  cmd->add_option("--exposure-variation", o->exposure_variation,
                  "Relative brightness change over time (0: constant)")
      ->check(CLI::Range(0.0, 0.9));
  cmd->add_flag("--no-photos", o->no_photos, "Procedural textures only");
  cmd->add_option("--drop", o->drop, "Frames A:B left out of the sequence (a gap); repeatable");
  cmd->add_option("--cover", o->cover, "Frames A:B of a covered lens (uniform dark); repeatable");
  cmd->add_option("--kidnap", o->kidnap,
                  "Frames A:B rendered in another scene (no ground truth); repeatable");
  cmd->add_option("--teleport", o->teleport,
                  "FRAME:TIME: from this frame on the camera goes on from TIME s along its path "
                  "(a jump to another, possibly mapped, place)");
  cmd->add_option("--kidnap-scenario", o->kidnap_scenario,
                  "The other scene of --kidnap (default: block_forward, or room for the others)");
  cmd->add_option("--out", o->out, "Output dataset folder")->required();
  cmd->footer(
      "Writes DIR/images/NNNNNN.png, images.txt, groundtruth.txt (TUM, T_wc) and the camera "
      "(calib_results.txt for OCamCalib, a Kalibr camera.yaml for other models); the lists are "
      "rewritten every 25 frames, so an interrupted "
      "run leaves a valid shorter dataset.");
  cmd->callback([o]() { run_synth(*o); });
}

}  // namespace cubemap_cli
