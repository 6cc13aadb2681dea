#include "synth_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cubemap/builtin_cameras.h"
#include "cubemap/ocam_io.h"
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
  std::string calib;
  std::string size;
  std::string out;
  synth::RenderOptions render;
  double exposure_variation = 0.0;
  bool no_photos = false;
};

cubemap::OcamModel synth_camera(const SynthOptions& o) {
  cubemap::OcamModel camera =
      o.calib.empty() ? cubemap::lafida_cam0_camera() : cubemap::read_ocam_model(o.calib);
  if (o.size.empty()) return camera;
  int width = 0, height = 0;
  char extra = 0;
  if (std::sscanf(o.size.c_str(), "%dx%d%c", &width, &height, &extra) != 2 || width < 16 ||
      height < 16 || width > 8192 || height > 8192) {
    throw std::runtime_error("--size: expected WIDTHxHEIGHT, e.g. 754x480, got '" + o.size + "'");
  }
  const double scale = static_cast<double>(width) / camera.width();
  cubemap::OcamParams params = camera.scaled(scale, width, height).params();
  params.center.y() += 0.5 * (height - camera.height() * scale);  // crop or pad about the centre
  return cubemap::OcamModel(params);
}

void run_synth(const SynthOptions& o) {
  const auto kind = synth::scenario_from_name(o.scenario);
  if (!kind) throw std::runtime_error("--scenario: unknown scenario '" + o.scenario + "'");
  const cubemap::OcamModel camera = synth_camera(o);
  const synth::Scenario scenario = synth::make_scenario(*kind, o.seed, !o.no_photos);
  const int frames =
      o.frames > 0 ? o.frames : static_cast<int>(std::floor(scenario.duration_s * o.fps));
  if (!scenario.loops && (frames - 1) / o.fps > scenario.duration_s + 1e-9) {
    throw std::runtime_error("--frames: scenario '" + o.scenario + "' lasts " +
                             std::to_string(scenario.duration_s) + " s, " + std::to_string(frames) +
                             " frames at " + std::to_string(o.fps) + " fps do not fit");
  }
  const fs::path out(o.out);
  ensure_directory(out / "images");
  const synth::FisheyeRenderer renderer(camera, o.render);
  std::cout << "synth: scenario " << o.scenario << ", " << frames << " frames at " << o.fps
            << " fps, camera " << camera.width() << "x" << camera.height() << " ("
            << camera.fov_degrees() << " deg), " << scenario.scene->quads.size() << " surfaces, "
            << scenario.scene->textures.size() << " textures" << std::endl;

  std::vector<DatasetFrame> listed;
  Trajectory groundtruth;
  const auto path = scenario.path;
  const auto pose_at = [path](double t) { return path->world_from_cam(t); };
  Progress progress("synth", static_cast<size_t>(frames));
  for (int i = 0; i < frames; ++i) {
    const double t = i / o.fps;
    const float gain =
        static_cast<float>(1.0 + o.exposure_variation * std::sin(2 * M_PI * t / 7.0));
    const cv::Mat frame =
        renderer.render(*scenario.scene, pose_at, t, gain, o.seed * 100000ull + i);
    char name[32];
    std::snprintf(name, sizeof(name), "images/%06d.png", i);
    write_image_atomically(out / name, frame);
    listed.push_back({t, name, 0});
    groundtruth.push_back({t, pose_at(t)});
    // Keep the folder a valid (shorter) dataset should the run stop here.
    if ((i + 1) % kListRewriteEvery == 0 || i + 1 == frames) {
      write_dataset_files(out.string(), camera, listed, &groundtruth);
    }
    progress.update(static_cast<size_t>(i + 1));
  }
  progress.finish();
  std::cout << "synth: wrote " << frames << " frames, images.txt, groundtruth.txt and "
            << "calib_results.txt to " << out.string() << std::endl;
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
  cmd->add_option("--calib", o->calib,
                  "Camera (calib_results.txt or CubemapSLAM YAML); default: built-in Lafida cam0");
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
  cmd->add_option("--out", o->out, "Output dataset folder")->required();
  cmd->footer(
      "Writes DIR/images/NNNNNN.png, images.txt, groundtruth.txt (TUM, T_wc) and "
      "calib_results.txt; the lists are rewritten every 25 frames, so an interrupted "
      "run leaves a valid shorter dataset.");
  cmd->callback([o]() { run_synth(*o); });
}

}  // namespace cubemap_cli
