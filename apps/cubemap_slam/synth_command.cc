#include "synth_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <opencv2/core.hpp>
#include <optional>

#include "camera_loading.h"
#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/io/atomic_file.h"
#include "cubemap_slam/io/dataset.h"
#include "cubemap_slam/io/rig_dataset.h"
#include "cubemap_slam/synth/camera_effects.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/random_sequence.h"
#include "cubemap_slam/synth/scenarios.h"
#include "cubemap_slam/synth/texture.h"
#include "image_files.h"
#include "progress.h"
#include "synth_rigs.h"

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
  std::vector<std::string> gain_steps;  // "T:F[:SETTLE]"
  double gamma = 1.0;
  int jpeg_quality = 0;
  bool no_photos = false;
  // --random: the sequence, effects and frame rate drawn from this seed; the options given
  // explicitly (counted by CLI11) override what was drawn.
  std::optional<unsigned> random;
  std::function<bool(const char*)> given;
  // Faults for relocalization tests, frame ranges "A:B" (half open).
  std::vector<std::string> drop, cover, kidnap;
  std::string kidnap_scenario;
  std::string teleport;  // "A:T": from frame A on, the camera goes on from path time T
  std::string spin;      // "S[:RATE]": S seconds of turning in place at RATE deg/s first
  std::string rig;       // every camera of a rig (synth_rig), in the EuRoC / TUM-VI layout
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

std::vector<synth::GainStep> parse_gain_steps(const std::vector<std::string>& texts) {
  std::vector<synth::GainStep> steps;
  for (const std::string& t : texts) {
    synth::GainStep g;
    char extra = 0;
    const int n =
        std::sscanf(t.c_str(), "%lf:%lf:%lf%c", &g.time_s, &g.factor, &g.settle_s, &extra);
    if ((n != 2 && n != 3) || g.time_s < 0.0 || g.factor <= 0.0 || g.settle_s <= 0.0) {
      throw std::runtime_error(
          "--gain-step: expected TIME:FACTOR[:SETTLE] (seconds, factor > 0, "
          "settle > 0 s), got '" +
          t + "'");
    }
    steps.push_back(g);
  }
  return steps;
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

// What a run renders: a built-in scenario or a random sequence, and the camera's effects.
struct SynthPlan {
  std::string name;
  synth::Scenario scenario;
  synth::RenderOptions render;
  synth::ExposureSchedule exposure;
  double gamma = 1.0;
  int jpeg_quality = 0;
  double fps = 30.0;
  std::string sequence_json;  // the random sequence's description (sequence.json)
};

SynthPlan plan_synth(const SynthOptions& o) {
  SynthPlan plan;
  const auto given = [&](const char* option) { return o.given && o.given(option); };
  if (o.random) {
    const synth::RandomSequence r = synth::make_random_sequence(
        *o.random, o.no_photos ? std::vector<std::string>{} : synth::texture_pool_files());
    plan.name = "random " + std::to_string(*o.random);
    plan.scenario = r.scenario;
    plan.render = r.render;
    plan.exposure = r.effects.exposure;
    plan.gamma = r.effects.gamma;
    plan.jpeg_quality = r.effects.jpeg_quality;
    plan.fps = r.fps;
    plan.sequence_json = synth::random_sequence_json(r);
  } else {
    const auto kind = synth::scenario_from_name(o.scenario);
    if (!kind) throw std::runtime_error("--scenario: unknown scenario '" + o.scenario + "'");
    plan.name = o.scenario;
    plan.scenario = make_scenario_or_fail(*kind, o);
    plan.render = o.render;
    plan.fps = o.fps;
  }
  // Explicit options override a random sequence's draw (and set a scenario's effects).
  if (!o.random || given("--fps")) plan.fps = o.fps;
  if (!o.random || given("--supersampling")) plan.render.supersampling = o.render.supersampling;
  if (!o.random || given("--noise")) plan.render.noise_sigma = o.render.noise_sigma;
  if (!o.random || given("--vignetting")) plan.render.vignetting = o.render.vignetting;
  if (!o.random || given("--motion-blur"))
    plan.render.motion_blur_samples = o.render.motion_blur_samples;
  if (!o.random || given("--exposure-time")) plan.render.exposure_s = o.render.exposure_s;
  if (!o.random || given("--rolling-shutter"))
    plan.render.rolling_shutter_s = o.render.rolling_shutter_s;
  if (!o.random || given("--exposure-variation")) {
    plan.exposure.wave_amplitude = o.exposure_variation;
    plan.exposure.wave_period_s = 7.0;
  }
  if (!o.random || given("--gain-step")) plan.exposure.steps = parse_gain_steps(o.gain_steps);
  if (!o.random || given("--gamma")) plan.gamma = o.gamma;
  if (!o.random || given("--jpeg-quality")) plan.jpeg_quality = o.jpeg_quality;
  plan.render.validate();
  return plan;
}

/// --spin "S[:RATE]" (seconds, degrees per second; default rate 60).
synth::SpinStart parse_spin(const std::string& text) {
  synth::SpinStart spin;
  if (text.empty()) return spin;
  double rate_degrees = 60.0;
  char extra = 0;
  const int read = std::sscanf(text.c_str(), "%lf:%lf%c", &spin.seconds, &rate_degrees, &extra);
  if ((read != 1 && read != 2) || !(spin.seconds > 0.0) || !std::isfinite(spin.seconds) ||
      !std::isfinite(rate_degrees) || rate_degrees == 0.0 || std::abs(rate_degrees) > 720.0)
    throw std::runtime_error(
        "--spin: expected SECONDS[:RATE] (seconds > 0, 0 < |rate| <= 720 deg/s), got '" + text +
        "'");
  spin.rate = rate_degrees * M_PI / 180.0;
  return spin;
}

/// One camera rendered: its model and where it sits on the body (the path's frame).
struct View {
  cubemap::CameraModel camera;
  cubemap::Rigid3d body_from_cam;
};

std::vector<View> synth_views(const SynthOptions& o, const cubemap::CameraRig* rig) {
  if (!rig) return {View{synth_camera(o), cubemap::Rigid3d()}};
  std::vector<View> views;
  for (const cubemap::RigCamera& c : rig->cameras)
    views.push_back({c.camera, c.cam_from_body.inverse()});
  return views;
}

void run_synth(const SynthOptions& o) {
  if (!o.rig.empty() && (!o.calib.empty() || !o.size.empty()))
    throw std::runtime_error("--rig: its cameras are the rig's (no --calib or --size with it)");
  const std::optional<cubemap::CameraRig> rig =
      o.rig.empty() ? std::nullopt : std::optional<cubemap::CameraRig>(synth_rig(o.rig));
  const std::vector<View> views = synth_views(o, rig ? &*rig : nullptr);
  const cubemap::CameraModel& camera = views[0].camera;
  const SynthPlan plan = plan_synth(o);
  const synth::Scenario& scenario = plan.scenario;
  const double fps = plan.fps;
  const synth::SpinStart spin = parse_spin(o.spin);
  const double duration = scenario.duration_s + spin.seconds;
  const int frames = o.frames > 0 ? o.frames : static_cast<int>(std::floor(duration * fps));
  if (!scenario.loops && (frames - 1) / fps > duration + 1e-9) {
    throw std::runtime_error(
        "--frames: " + (o.random ? plan.name : "scenario '" + o.scenario + "'") + " lasts " +
        std::to_string(duration) + " s, " + std::to_string(frames) + " frames at " +
        std::to_string(fps) + " fps do not fit");
  }
  const std::vector<FrameRange> drop = parse_ranges(o.drop, "--drop");
  const std::vector<FrameRange> cover = parse_ranges(o.cover, "--cover");
  const std::vector<FrameRange> kidnap = parse_ranges(o.kidnap, "--kidnap");
  std::optional<synth::Scenario> elsewhere;
  if (!kidnap.empty()) {
    const bool in_room = !o.random && o.scenario == "room";
    const std::string other =
        !o.kidnap_scenario.empty() ? o.kidnap_scenario : (in_room ? "block_forward" : "room");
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
    const double t = i / fps;
    return teleport_frame >= 0 && i >= teleport_frame ? teleport_time + (i - teleport_frame) / fps
                                                      : t;
  };
  const fs::path out(o.out);
  if (rig)
    for (size_t c = 0; c < views.size(); ++c)
      ensure_directory(out / "mav0" / ("cam" + std::to_string(c)) / "data");
  else
    ensure_directory(out / "images");
  std::vector<synth::FisheyeRenderer> renderers;
  for (const View& v : views) renderers.emplace_back(v.camera, plan.render);
  if (!plan.sequence_json.empty())
    write_file_atomically((out / "sequence.json").string(), plan.sequence_json + "\n");
  std::cout << "synth: " << (o.random ? "" : "scenario ") << plan.name << ", " << frames
            << " frames at " << fps << " fps, "
            << (rig ? "rig " + o.rig + " of " + std::to_string(views.size()) + " cameras, cam0 "
                    : "camera ")
            << cubemap::model_name(camera) << " " << cubemap::image_size(camera).x() << "x"
            << cubemap::image_size(camera).y() << " (" << cubemap::fov_degrees(camera) << " deg), "
            << scenario.scene->quads.size() << " surfaces, " << scenario.scene->textures.size()
            << " textures" << std::endl;

  std::vector<DatasetFrame> listed;
  std::vector<RigFrame> rig_frames;
  Trajectory groundtruth;
  const auto write_lists = [&] {
    if (rig)
      write_rig_dataset_files(out.string(), *rig, rig_frames, &groundtruth);
    else
      write_dataset_files(out.string(), camera, listed, &groundtruth);
  };
  const auto path = scenario.path;
  const auto pose_at = [path, spin](double t) { return spin.world_from_cam(*path, t); };
  Progress progress("synth", static_cast<size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    const double t = i / fps;
    if (in_any(drop, i)) {
      progress.update(static_cast<size_t>(i + 1));
      continue;  // a gap in the stream: neither image nor ground truth
    }
    const float gain = static_cast<float>(plan.exposure.gain(t));
    RigFrame rig_frame;
    rig_frame.timestamp_ns = std::llround(t * 1e9);
    for (size_t c = 0; c < views.size(); ++c) {
      const View& view = views[c];
      // Another walk through the same scene, and another camera, get their own noise.
      const uint64_t noise_seed =
          (o.random ? *o.random : o.seed) * 100000ull + i + 50000ull * (o.walk - 1) + 7919ull * c;
      const cubemap::Rigid3d body_from_cam = view.body_from_cam;
      cv::Mat frame;
      if (in_any(cover, i)) {
        frame = synth::covered_lens_frame(view.camera, std::max(plan.render.noise_sigma, 1.0),
                                          noise_seed);
      } else if (in_any(kidnap, i)) {
        const auto other_path = elsewhere->path;
        const double u = std::fmod(t, elsewhere->duration_s);
        frame = renderers[c].render(
            *elsewhere->scene,
            [other_path, body_from_cam](double x) {
              return other_path->world_from_cam(x) * body_from_cam;
            },
            u, gain, noise_seed);
      } else {
        // The renderer's time drives the path and the scene's moving objects alike.
        const double shift = t - path_time(i);
        frame = renderers[c].render(
            *scenario.scene, [&](double x) { return pose_at(x - shift) * body_from_cam; }, t, gain,
            noise_seed);
      }
      if (plan.gamma != 1.0) frame = synth::apply_gamma(frame, plan.gamma);
      const char* extension = plan.jpeg_quality > 0 ? ".jpg" : ".png";
      std::string name;
      if (rig) {
        name = "mav0/cam" + std::to_string(c) + "/data/" +
               rig_image_name(rig_frame.timestamp_ns, extension);
      } else {
        char numbered[32];
        std::snprintf(numbered, sizeof(numbered), "images/%06d%s", i, extension);
        name = numbered;
      }
      if (plan.jpeg_quality > 0) {
        std::vector<uchar> bytes;
        synth::jpeg_round_trip(frame, plan.jpeg_quality, &bytes);
        write_file_atomically(
            (out / name).string(),
            std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
      } else {
        write_image_atomically(out / name, frame);
      }
      rig_frame.images.push_back(name);
      if (!rig) listed.push_back({t, name, 0});
    }
    rig_frames.push_back(rig_frame);
    // Frames of another scene have no pose in this one.
    if (!in_any(kidnap, i)) groundtruth.push_back({t, pose_at(path_time(i))});
    // Keep the folder a valid (shorter) dataset should the run stop here.
    if ((i + 1) % kListRewriteEvery == 0) write_lists();
    progress.update(static_cast<size_t>(i + 1));
  }
  progress.finish();
  if (rig_frames.empty()) throw std::runtime_error("--drop: every frame was dropped");
  write_lists();
  if (rig) {
    std::cout << "synth: wrote " << rig_frames.size() << " of " << frames << " frames of "
              << views.size() << " cameras (mav0/camN/data.csv), mav0/mocap0/data.csv (the "
              << "body, " << rig->body << ") and rig.yaml to " << out.string() << std::endl;
    return;
  }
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
  cmd->add_option("--exposure-time", o->render.exposure_s,
                  "Time the motion blur's poses span, seconds")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--rolling-shutter", o->render.rolling_shutter_s,
                  "Rolling shutter: seconds from the top row's exposure to the bottom row's "
                  "(0: global shutter; ground truth is the middle row's pose)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--gain-step", o->gain_steps,
                  "TIME:FACTOR[:SETTLE]: an abrupt exposure change at TIME s that auto exposure "
                  "brings back over SETTLE s (default 0.5); repeatable");
  cmd->add_option("--gamma", o->gamma, "Response curve 255 (v / 255)^GAMMA (1: linear)")
      ->check(CLI::Range(0.1, 10.0));
  cmd->add_option("--jpeg-quality", o->jpeg_quality,
                  "Store the frames as JPEG of this quality (0: PNG, lossless)")
      ->check(CLI::Range(0, 100));
  cmd->add_option("--random", o->random,
                  "Render a random sequence drawn from this seed (scene, path, mounting, speed, "
                  "frame rate, camera effects; sequence.json says what was drawn); options "
                  "given explicitly override the draw")
      ->excludes("--scenario")
      ->excludes("--walk");
  cmd->add_flag("--no-photos", o->no_photos, "Procedural textures only");
  cmd->add_option("--drop", o->drop, "Frames A:B left out of the sequence (a gap); repeatable");
  cmd->add_option("--cover", o->cover, "Frames A:B of a covered lens (uniform dark); repeatable");
  cmd->add_option("--kidnap", o->kidnap,
                  "Frames A:B rendered in another scene (no ground truth); repeatable");
  cmd->add_option("--teleport", o->teleport,
                  "FRAME:TIME: from this frame on the camera goes on from TIME s along its path "
                  "(a jump to another, possibly mapped, place)");
  cmd->add_option("--spin", o->spin,
                  "SECONDS[:RATE]: first turn in place for SECONDS at RATE deg/s (default 60) "
                  "about the vertical through the camera (the rig's body origin), then follow the "
                  "path: a pure-rotation start");
  cmd->add_option("--kidnap-scenario", o->kidnap_scenario,
                  "The other scene of --kidnap (default: block_forward, or room for the others)");
  cmd->add_option("--rig", o->rig,
                  "Render every camera of a rig: stereo (two 512x512 195-degree KB cameras 10 cm "
                  "apart), lafida3 (three 190-degree OCamCalib cameras: front, left, right), "
                  "dual360 (two 200-degree fisheyes back to back, 3 cm apart) or a rig "
                  "calibration file; written in the EuRoC / TUM-VI layout (mav0/camN/)");
  cmd->add_option("--out", o->out, "Output dataset folder")->required();
  cmd->footer(
      "Writes DIR/images/NNNNNN.png, images.txt, groundtruth.txt (TUM, T_wc) and the camera "
      "(calib_results.txt for OCamCalib, a Kalibr camera.yaml for other models); the lists are "
      "rewritten every 25 frames, so an interrupted "
      "run leaves a valid shorter dataset.");
  o->given = [cmd](const char* option) { return cmd->count(option) > 0; };
  cmd->callback([o]() { run_synth(*o); });
}

}  // namespace cubemap_cli
