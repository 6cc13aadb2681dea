#include "calib_command.h"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "camera_loading.h"
#include "cubemap/camera_models/camera_file.h"
#include "cubemap/camera_models/camera_rig_file.h"
#include "cubemap/camera_models/model_comparison.h"
#include "cubemap/camera_models/model_fitting.h"
#include "cubemap_slam/io/atomic_file.h"
#include "cubemap_slam/io/rig_dataset.h"

namespace cubemap_cli {
namespace {

struct ConvertOptions {
  std::string from, to, out;
  size_t camera = 0;
  double fov = 0.0;  ///< degrees, full angle; 0: the file's
};

void run_convert(const ConvertOptions& o) {
  cubemap::FitTarget target;
  if (!cubemap::parse_fit_target(o.to, &target))
    throw std::runtime_error("--to " + o.to + ": expected ocam, kb, ds, eucm or ucm");
  const cubemap::CameraModel source = load_camera_file(o.from, o.fov, o.camera);
  if (o.fov <= 0.0 && cubemap::fov_from_image_extent(source)) {
    std::cout << "calib convert: note: " << o.from
              << " gives no field of view: fitted up to where the image corners reach; give "
                 "--fov for the lens'\n";
  }
  cubemap::FitReport report;
  cubemap::CameraModel fitted = [&] {
    try {
      return cubemap::fit_camera_model(source, target, &report);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(o.from + ": " + e.what());
    }
  }();
  cubemap_slam::write_file_atomically(o.out, cubemap::camera_file_text(fitted));
  char line[400];
  std::snprintf(line, sizeof(line),
                "calib convert: %s camera %zu (%s) -> %s: RMS %.4f px, max %.4f px over %zu rays "
                "up to %.1f deg; within 0.1 px up to %.1f deg",
                o.from.c_str(), o.camera, std::string(cubemap::model_name(source)).c_str(),
                std::string(cubemap::model_name(fitted)).c_str(), report.rms_px, report.max_px,
                report.rays, report.fitted_up_to_deg, report.holds_up_to_deg);
  std::cout << line << "\n";
  if (report.roll_deg != 0.0) {
    std::snprintf(line, sizeof(line),
                  "calib convert: the new camera's frame is turned %.4f deg about the optical "
                  "axis (OCamCalib's affine matrix turns the image; %s cannot)",
                  report.roll_deg, std::string(cubemap::model_name(fitted)).c_str());
    std::cout << line << "\n";
  }
  std::cout << "calib convert: wrote " << o.out << "\n";
}

struct CompareOptions {
  std::string a, b;
  size_t camera_a = 0, camera_b = 0;
};

void run_compare(const CompareOptions& o) {
  const cubemap::CameraModel a = load_camera_file(o.a, 0.0, o.camera_a);
  const cubemap::CameraModel b = load_camera_file(o.b, 0.0, o.camera_b);
  const cubemap::CameraComparison c = [&] {
    try {
      return cubemap::compare_cameras(a, b);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(o.a + " and " + o.b + ": " + e.what());
    }
  }();
  char line[400];
  std::snprintf(line, sizeof(line),
                "calib compare: %s (%s) and %s (%s): RMS %.4f px, max %.4f px over %zu pixels up "
                "to %.1f deg; roll %.4f deg",
                o.a.c_str(), std::string(cubemap::model_name(a)).c_str(), o.b.c_str(),
                std::string(cubemap::model_name(b)).c_str(), c.rms_px, c.max_px, c.pixels,
                c.up_to_deg, c.roll_deg);
  std::cout << line << "\n";
}

struct RigOptions {
  std::string file, out;
};

/// x, or 0 where printing it to 4 decimals would show "-0.0000".
double printable(double x) { return std::abs(x) < 5e-5 ? 0.0 : x; }

/// Each camera of a rig (model, size, field of view, where it sits and looks in the body
/// frame), each pair's baseline and the angle between their optical axes; with `out`, the rig
/// in our rig YAML with each camera in a file of its own beside it.
void run_rig(const RigOptions& o) {
  const cubemap::CameraRig rig = cubemap::read_camera_rig(o.file);
  std::cout << "calib rig: " << o.file << ": " << rig.size() << " camera"
            << (rig.size() == 1 ? "" : "s") << ", body frame " << rig.body << "\n";
  char line[400];
  for (const cubemap::RigCamera& c : rig.cameras) {
    const cubemap::Rigid3d body_from_cam = c.cam_from_body.inverse();
    const Eigen::Vector3d centre = body_from_cam.translation;
    const Eigen::Vector3d axis = body_from_cam.rotation * Eigen::Vector3d::UnitZ();
    const Eigen::Vector2i size = cubemap::image_size(c.camera);
    std::snprintf(line, sizeof(line),
                  "  %s: %s %dx%d, field of view %.1f deg%s; centre (%.4f, %.4f, %.4f) m, "
                  "looking along (%.3f, %.3f, %.3f) in the body frame",
                  c.name.c_str(), std::string(cubemap::model_name(c.camera)).c_str(), size.x(),
                  size.y(), 2.0 * cubemap::field_of_view_half_angle(c.camera) * 180.0 / M_PI,
                  cubemap::fov_from_image_extent(c.camera) ? " (to the image corners)" : "",
                  printable(centre.x()), printable(centre.y()), printable(centre.z()),
                  printable(axis.x()), printable(axis.y()), printable(axis.z()));
    std::cout << line << "\n";
  }
  for (size_t a = 0; a < rig.size(); ++a)
    for (size_t b = a + 1; b < rig.size(); ++b) {
      const cubemap::Rigid3d b_from_a = rig.cam_from_cam(b, a);
      std::snprintf(line, sizeof(line), "  %s - %s: baseline %.4f m, optical axes %.2f deg apart",
                    rig.cameras[a].name.c_str(), rig.cameras[b].name.c_str(), rig.baseline(a, b),
                    cubemap::angle_between(Eigen::Vector3d::UnitZ(),
                                           b_from_a.rotation * Eigen::Vector3d::UnitZ()) *
                        180.0 / M_PI);
      std::cout << line << "\n";
    }
  if (o.out.empty()) return;
  cubemap_slam::write_camera_rig(o.out, rig);
  std::cout << "calib rig: wrote " << o.out << " and its " << rig.size() << " camera file"
            << (rig.size() == 1 ? "" : "s") << "\n";
}

}  // namespace

void add_calib_command(CLI::App& app) {
  CLI::App* calib = app.add_subcommand("calib", "Camera calibration files");
  calib->require_subcommand(1);
  auto o = std::make_shared<ConvertOptions>();
  CLI::App* convert = calib->add_subcommand(
      "convert",
      "Fit another camera model to a calibration (any file --calib takes) over its field of "
      "view: prints the RMS and largest pixel error and the angle up to which it holds");
  convert
      ->add_option("--from", o->from,
                   "Calibration file (Kalibr, basalt, ORB-SLAM3, OpenCV, "
                   "stella_vslam, OCamCalib, CubemapSLAM)")
      ->required();
  convert->add_option("--cam", o->camera, "Camera of the file (0 for cam0)")->capture_default_str();
  convert->add_option("--to", o->to, "ocam (calib_results.txt) or kb, ds, eucm, ucm (Kalibr YAML)")
      ->required();
  convert->add_option("--out", o->out, "Output file")->required();
  convert
      ->add_option("--fov", o->fov,
                   "The lens' field of view, degrees (full angle): rays up to it are fitted "
                   "(default: the file's)")
      ->check(CLI::Range(10.0, 360.0));
  convert->callback([o]() { run_convert(*o); });

  auto c = std::make_shared<CompareOptions>();
  CLI::App* compare = calib->add_subcommand(
      "compare",
      "Compare two calibrations of one camera (a conversion with its source, say): every 4th "
      "pixel that both give a ray, through one and back through the other after the roll "
      "that aligns them; prints the RMS and largest pixel distance");
  compare->add_option("--a", c->a, "First calibration file")->required();
  compare->add_option("--b", c->b, "Second calibration file")->required();
  compare->add_option("--cam-a", c->camera_a, "Camera of the first file")->capture_default_str();
  compare->add_option("--cam-b", c->camera_b, "Camera of the second file")->capture_default_str();
  compare->callback([c]() { run_compare(*c); });

  auto r = std::make_shared<RigOptions>();
  CLI::App* rig = calib->add_subcommand(
      "rig",
      "Print a camera rig (a Kalibr camchain with T_cn_cnm1 or T_cam_imu, basalt's JSON, "
      "ORB-SLAM3 stereo settings, our rig YAML, or any one-camera file): each camera and where "
      "it sits in the body frame, each pair's baseline; --out writes it as our rig YAML");
  rig->add_option("file", r->file, "Calibration file")->required();
  rig->add_option("--out", r->out,
                  "Write the rig here (our rig YAML), each camera beside it as <stem>_<camera>");
  rig->callback([r]() { run_rig(*r); });
}

}  // namespace cubemap_cli
