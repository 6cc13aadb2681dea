#include "remap_command.h"

#include <filesystem>
#include <iostream>
#include <memory>
#include <set>
#include <stdexcept>

#include "camera_loading.h"
#include "cubemap/builtin_cameras.h"
#include "cubemap/cubemap_remapper.h"
#include "demo_scene.h"
#include "image_files.h"
#include "progress.h"

namespace cubemap_cli {
namespace fs = std::filesystem;

namespace {

struct RemapOptions {
  std::string calib;
  double fov_degrees = 0.0;
  int face_size = 650;
  int margin = 0;
  std::string layout = "cross";
  std::vector<std::string> inputs;
  std::string out;
  bool demo = false;
};

cubemap::CameraModel load_camera(const RemapOptions& options) {
  if (options.calib.empty()) {
    if (options.fov_degrees <= 0.0) return cubemap::lafida_cam0_camera();
    return cubemap::with_fov_degrees(cubemap::lafida_cam0_camera(), options.fov_degrees);
  }
  return load_camera_file(options.calib, options.fov_degrees);
}

void write_outputs(const cubemap::CubemapRemapper& remapper, const cv::Mat& fisheye,
                   const std::string& stem, const fs::path& out, bool cross_layout) {
  if (cross_layout) {
    cv::Mat cross;
    remapper.remap_cross(fisheye, cross);
    write_image_atomically(out / (stem + "_cross.png"), cross);
    return;
  }
  cubemap::CubemapImages images;
  remapper.remap(fisheye, images);
  for (cubemap::CubeFace face : remapper.faces()) {
    write_image_atomically(out / (stem + "_" + std::string(cubemap::face_name(face)) + ".png"),
                           images.faces[cubemap::index_of(face)]);
  }
}

void write_masks(const cubemap::CubemapRemapper& remapper, const fs::path& out, bool cross_layout) {
  if (cross_layout) {
    write_image_atomically(out / "mask_cross.png", remapper.cross_mask());
    return;
  }
  for (cubemap::CubeFace face : remapper.faces()) {
    write_image_atomically(out / ("mask_" + std::string(cubemap::face_name(face)) + ".png"),
                           remapper.mask(face));
  }
}

void run_remap(const RemapOptions& options) {
  if (options.inputs.empty() && !options.demo) {
    throw std::runtime_error("no input images: name files or folders, or use --demo");
  }
  const cubemap::CameraModel camera = load_camera(options);
  const std::vector<fs::path> files = collect_image_files(options.inputs);
  std::set<std::string> stems;
  for (const fs::path& file : files) {
    if (!stems.insert(file.stem().string()).second) {
      throw std::runtime_error(file.string() + ": another input has the same name stem '" +
                               file.stem().string() + "'; outputs would overwrite each other");
    }
  }
  const fs::path out(options.out);
  ensure_directory(out);
  const bool cross_layout = options.layout == "cross";
  const cubemap::CubemapRemapper remapper(camera, options.face_size, options.margin);
  std::cout << "remap: camera " << cubemap::model_name(camera) << " "
            << cubemap::image_size(camera).x() << "x" << cubemap::image_size(camera).y()
            << ", field of view " << cubemap::fov_degrees(camera) << " deg, "
            << remapper.faces().size() << " faces of " << options.face_size << " px (margin "
            << options.margin << ")";
  const auto* ocam = std::get_if<cubemap::OcamModel>(&camera);
  if (ocam != nullptr && ocam->inverse_poly_was_fitted()) {
    std::cout << ", fitted inverse polynomial (max error " << ocam->inverse_poly_max_error_px()
              << " px)";
  }
  std::cout << std::endl;
  write_masks(remapper, out, cross_layout);

  if (options.demo) {
    const cv::Mat fisheye = render_demo_fisheye(camera);
    write_image_atomically(out / "demo_fisheye.png", fisheye);
    write_outputs(remapper, fisheye, "demo_fisheye", out, cross_layout);
  }
  Progress progress("remap", files.size());
  for (size_t i = 0; i < files.size(); ++i) {
    const cv::Mat fisheye = read_image(files[i]);
    const Eigen::Vector2i size = cubemap::image_size(camera);
    if (fisheye.cols != size.x() || fisheye.rows != size.y()) {
      throw std::runtime_error(files[i].string() + ": image is " + std::to_string(fisheye.cols) +
                               "x" + std::to_string(fisheye.rows) + ", the camera is " +
                               std::to_string(size.x()) + "x" + std::to_string(size.y()));
    }
    write_outputs(remapper, fisheye, files[i].stem().string(), out, cross_layout);
    progress.update(i + 1, files[i].filename().string());
  }
  progress.finish();
  std::cout << "remap: wrote " << files.size() + (options.demo ? 1 : 0) << " image(s) to "
            << out.string() << std::endl;
}

}  // namespace

void add_remap_command(CLI::App& app) {
  auto options = std::make_shared<RemapOptions>();
  CLI::App* cmd = app.add_subcommand(
      "remap", "Remap fisheye images onto cube faces (or the unfolded cross image)");
  cmd->add_option("inputs", options->inputs, "Fisheye images or folders of images");
  cmd->add_option("--calib", options->calib,
                  "Camera: any calibration file (OCamCalib, Kalibr, basalt, ORB-SLAM3, OpenCV, "
                  "stella_vslam, CubemapSLAM YAML; default: the built-in Lafida cam0, 754x480, "
                  "190 deg)");
  cmd->add_option("--fov", options->fov_degrees,
                  "Full field of view in degrees (default: from the camera file, or derived)")
      ->check(CLI::Range(1.0, 360.0));
  cmd->add_option("--face-size", options->face_size, "Cube face side W in pixels")
      ->check(CLI::Range(16, 4096));
  cmd->add_option("--margin", options->margin,
                  "Extra pixels rendered on each side of every face (faces layout)")
      ->check(CLI::Range(0, 512));
  cmd->add_option("--layout", options->layout, "Output: 'cross' (one image) or 'faces'")
      ->check(CLI::IsMember({"cross", "faces"}));
  cmd->add_option("--out", options->out, "Output folder")->required();
  cmd->add_flag("--demo", options->demo,
                "Also remap a built-in synthetic fisheye frame (written as demo_fisheye.png)");
  cmd->footer(
      "Writes <stem>_<face>.png (face: front right left top bottom back) or <stem>_cross.png, "
      "and the validity masks mask_<face>.png or mask_cross.png.");
  cmd->callback([options]() { run_remap(*options); });
}

}  // namespace cubemap_cli
