// The Python module `cubemap`: libcubemap's cameras, cube remapping and two-view geometry on
// numpy arrays. Arrays of points are (N, 3) rays or (N, 2) pixels in float64; images are
// uint8 arrays of (H, W) or (H, W, 3). Camera frame x right, y down, z forward; pixel (u, v)
// = (column, row).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "cubemap/bearing_correspondence.h"
#include "cubemap/builtin_cameras.h"
#include "cubemap/camera_models/camera_file.h"
#include "cubemap/camera_models/camera_model.h"
#include "cubemap/camera_models/camera_rig_file.h"
#include "cubemap/cube_face.h"
#include "cubemap/cubemap_remapper.h"
#include "cubemap/essential_estimation.h"
#include "cubemap/file_format_error.h"
#include "cubemap/inlier_metrics.h"
#include "cubemap/version.h"

namespace py = pybind11;

namespace {

/// The Python face of a cubemap::CameraModel (a variant, which pybind11 would otherwise
/// convert to one of its alternatives).
struct Camera {
  cubemap::CameraModel model;
};

std::vector<Camera> cameras_of(const std::vector<cubemap::CameraModel>& models) {
  std::vector<Camera> out;
  for (const auto& m : models) out.push_back({m});
  return out;
}

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using ByteArray = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>;

/// Rows of an (N, columns) array; throws ValueError naming `what` for another shape.
size_t rows_of(const DoubleArray& a, py::ssize_t columns, const char* what) {
  if (a.ndim() != 2 || a.shape(1) != columns) {
    throw py::value_error(std::string(what) + " must be an (N, " + std::to_string(columns) +
                          ") array");
  }
  return static_cast<size_t>(a.shape(0));
}

DoubleArray new_points(size_t n, py::ssize_t columns) {
  return DoubleArray({static_cast<py::ssize_t>(n), columns});
}

py::array_t<bool> new_flags(size_t n) { return py::array_t<bool>(static_cast<py::ssize_t>(n)); }

/// A uint8 numpy image as a cv::Mat sharing its memory (the array outlives the Mat's use).
cv::Mat mat_of(const ByteArray& image) {
  if (image.ndim() == 2)
    return cv::Mat(static_cast<int>(image.shape(0)), static_cast<int>(image.shape(1)), CV_8UC1,
                   const_cast<uint8_t*>(image.data()));
  if (image.ndim() == 3 && image.shape(2) == 3)
    return cv::Mat(static_cast<int>(image.shape(0)), static_cast<int>(image.shape(1)), CV_8UC3,
                   const_cast<uint8_t*>(image.data()));
  throw py::value_error("the image must be a uint8 array of (H, W) or (H, W, 3)");
}

/// A copy of a cv::Mat (CV_8UC1 or CV_8UC3) as a numpy array.
py::array_t<uint8_t> array_of(const cv::Mat& mat) {
  const cv::Mat m = mat.isContinuous() ? mat : mat.clone();
  std::vector<py::ssize_t> shape = {m.rows, m.cols};
  if (m.channels() == 3) shape.push_back(3);
  py::array_t<uint8_t> out(shape);
  std::memcpy(out.mutable_data(), m.data, m.total() * m.elemSize());
  return out;
}

cubemap::FaceViews cube_faces(int face_size) {
  return cubemap::cube_face_views(cubemap::CubeGeometry(face_size));
}

cubemap::InlierMetricKind metric_kind(const std::string& name) {
  const auto kind = cubemap::metric_from_name(name);
  if (!kind) {
    throw py::value_error("unknown inlier metric '" + name +
                          "' (sin-theta, constant-angle, reprojection-angle, algebraic, "
                          "pixel-distance)");
  }
  return *kind;
}

/// Correspondences of two (N, 3) bearing arrays, each bearing measured on the cube face it
/// falls on, at pyramid level 0 or `levels` (N, optional).
std::vector<cubemap::BearingCorrespondence> correspondences_of(
    const DoubleArray& bearings1, const DoubleArray& bearings2,
    const std::optional<py::array_t<int, py::array::c_style | py::array::forcecast>>& levels) {
  const size_t n = rows_of(bearings1, 3, "bearings1");
  if (rows_of(bearings2, 3, "bearings2") != n)
    throw py::value_error("bearings1 and bearings2 must have the same number of rows");
  if (levels && (levels->ndim() != 1 || static_cast<size_t>(levels->shape(0)) != n))
    throw py::value_error("levels must be an (N,) array");
  const auto b1 = bearings1.unchecked<2>();
  const auto b2 = bearings2.unchecked<2>();
  std::vector<cubemap::BearingCorrespondence> out(n);
  for (size_t i = 0; i < n; ++i) {
    const int level = levels ? levels->at(static_cast<py::ssize_t>(i)) : 0;
    const auto k = static_cast<py::ssize_t>(i);
    out[i].view1 =
        cubemap::measure_on_cube(Eigen::Vector3d(b1(k, 0), b1(k, 1), b1(k, 2)).normalized(), level);
    out[i].view2 =
        cubemap::measure_on_cube(Eigen::Vector3d(b2(k, 0), b2(k, 1), b2(k, 2)).normalized(), level);
  }
  return out;
}

cubemap::InlierThreshold threshold_of(double sigma_px, double chi2) {
  cubemap::InlierThreshold threshold;
  threshold.sigma_px = sigma_px;
  threshold.chi2 = chi2;
  threshold.validate();
  return threshold;
}

Eigen::Matrix3d matrix_of(const DoubleArray& a, const char* what) {
  if (a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3)
    throw py::value_error(std::string(what) + " must be a (3, 3) array");
  Eigen::Matrix3d m;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m(r, c) = a.at(r, c);
  return m;
}

DoubleArray array_of(const Eigen::Matrix3d& m) {
  DoubleArray out({3, 3});
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out.mutable_at(r, c) = m(r, c);
  return out;
}

}  // namespace

PYBIND11_MODULE(cubemap, m) {
  m.doc() =
      "libcubemap from Python: fisheye camera models, cube-face remapping and bearing-vector "
      "two-view geometry (the CubemapSLAM paper's sin-theta inlier metric).";
  m.attr("__version__") = std::string(cubemap::version());
  py::register_exception<cubemap::FileFormatError>(m, "FileFormatError", PyExc_ValueError);

  py::class_<Camera>(m, "Camera", "A central camera in one of libcubemap's models.")
      .def_property_readonly(
          "model", [](const Camera& cam) { return std::string(cubemap::model_name(cam.model)); },
          "ocam, kb4, ds, eucm, ucm or pinhole-radtan")
      .def_property_readonly("width",
                             [](const Camera& cam) { return cubemap::image_size(cam.model).x(); })
      .def_property_readonly("height",
                             [](const Camera& cam) { return cubemap::image_size(cam.model).y(); })
      .def_property_readonly(
          "fov_degrees", [](const Camera& cam) { return cubemap::fov_degrees(cam.model); },
          "full field of view in degrees")
      .def(
          "project",
          [](const Camera& cam, const DoubleArray& rays) {
            const size_t n = rows_of(rays, 3, "rays");
            DoubleArray pixels = new_points(n, 2);
            py::array_t<bool> valid = new_flags(n);
            const auto in = rays.unchecked<2>();
            auto out = pixels.mutable_unchecked<2>();
            auto ok = valid.mutable_unchecked<1>();
            for (py::ssize_t i = 0; i < static_cast<py::ssize_t>(n); ++i) {
              Eigen::Vector2d pixel(std::nan(""), std::nan(""));
              ok(i) = cubemap::project(cam.model, Eigen::Vector3d(in(i, 0), in(i, 1), in(i, 2)),
                                       &pixel);
              if (!ok(i)) pixel.setConstant(std::nan(""));
              out(i, 0) = pixel.x(), out(i, 1) = pixel.y();
            }
            return py::make_tuple(pixels, valid);
          },
          py::arg("rays"),
          "Pixels (N, 2) of rays (N, 3, any length) and whether each is seen (inside the field "
          "of view and the image); NaN where not.")
      .def(
          "unproject",
          [](const Camera& cam, const DoubleArray& pixels) {
            const size_t n = rows_of(pixels, 2, "pixels");
            DoubleArray rays = new_points(n, 3);
            py::array_t<bool> valid = new_flags(n);
            const auto in = pixels.unchecked<2>();
            auto out = rays.mutable_unchecked<2>();
            auto ok = valid.mutable_unchecked<1>();
            for (py::ssize_t i = 0; i < static_cast<py::ssize_t>(n); ++i) {
              Eigen::Vector3d ray;
              ok(i) = cubemap::unproject(cam.model, Eigen::Vector2d(in(i, 0), in(i, 1)), &ray) &&
                      cubemap::in_field_of_view(cam.model, ray);
              if (!ok(i)) ray.setConstant(std::nan(""));
              for (int k = 0; k < 3; ++k) out(i, k) = ray(k);
            }
            return py::make_tuple(rays, valid);
          },
          py::arg("pixels"),
          "Unit rays (N, 3) of pixels (N, 2) and whether each has one inside the field of view; "
          "NaN where not.")
      .def(
          "with_fov",
          [](const Camera& cam, double fov_degrees) {
            return Camera{cubemap::with_field_of_view(cam.model, fov_degrees * M_PI / 360.0)};
          },
          py::arg("fov_degrees"), "The same camera with another full field of view.")
      .def("__repr__", [](const Camera& cam) {
        return "<cubemap.Camera " + std::string(cubemap::model_name(cam.model)) + " " +
               std::to_string(cubemap::image_size(cam.model).x()) + "x" +
               std::to_string(cubemap::image_size(cam.model).y()) + ">";
      });

  m.def(
      "read_cameras",
      [](const std::string& path) { return cameras_of(cubemap::read_camera_models(path)); },
      py::arg("path"),
      "Every camera of a calibration file, told by content: OCamCalib calib_results.txt, "
      "the CubemapSLAM YAML, Kalibr camchain, basalt JSON, ORB-SLAM3, OpenCV fisheye, "
      "stella_vslam. Raises cubemap.FileFormatError naming the file, line and key.");
  m.def(
      "read_camera",
      [](const std::string& path, size_t index) {
        return Camera{cubemap::read_camera_model(path, index)};
      },
      py::arg("path"), py::arg("index") = 0,
      "Camera `index` of a calibration file (see read_cameras).");
  m.def(
      "parse_cameras",
      [](const std::string& text, const std::string& name) {
        return cameras_of(cubemap::parse_camera_models(text, name));
      },
      py::arg("text"), py::arg("name") = "<text>", "read_cameras of a file's text.");
  m.def(
      "read_rig",
      [](const std::string& path) {
        const cubemap::CameraRig rig = cubemap::read_camera_rig(path);
        py::list cameras;
        for (const cubemap::RigCamera& c : rig.cameras) {
          py::array_t<double> pose({4, 4});
          auto t = pose.mutable_unchecked<2>();
          const Eigen::Matrix3d r = c.cam_from_body.rotation_matrix();
          for (int i = 0; i < 4; ++i)
            for (int j = 0; j < 4; ++j)
              t(i, j) = i == 3 ? (j == 3 ? 1.0 : 0.0)
                               : (j == 3 ? c.cam_from_body.translation(i) : r(i, j));
          py::dict camera;
          camera["name"] = c.name;
          camera["camera"] = Camera{c.camera};
          camera["cam_from_body"] = pose;
          cameras.append(camera);
        }
        py::dict out;
        out["body"] = rig.body;
        out["cameras"] = cameras;
        return out;
      },
      py::arg("path"),
      "The cameras of a rig with their poses: {'body': name, 'cameras': [{'name', 'camera', "
      "'cam_from_body' (4x4, x_cam = T x_body)}]}, from a Kalibr camchain, basalt JSON, "
      "ORB-SLAM3 stereo settings, a EuRoC sensor.yaml, our rig YAML or a one-camera file. "
      "Raises cubemap.FileFormatError naming the file, line and key.");
  m.def(
      "camera_file_text",
      [](const Camera& camera) { return cubemap::camera_file_text(camera.model); },
      py::arg("camera"),
      "The camera as calib_results.txt (OCamCalib) or a Kalibr camchain (other models).");
  m.def(
      "lafida_cam0", []() { return Camera{cubemap::lafida_cam0_camera()}; },
      "The built-in OCamCalib camera (Lafida cam0, 754x480, 190 degrees).");

  py::class_<cubemap::CubemapRemapper>(m, "CubemapRemapper",
                                       "Remaps fisheye images onto the cube faces the camera's "
                                       "field of view needs, W x W each (plus a margin).")
      .def(py::init([](const Camera& camera, int face_size, int margin) {
             if (face_size < 2 || margin < 0)
               throw py::value_error("face_size must be >= 2 and margin >= 0");
             return cubemap::CubemapRemapper(camera.model, face_size, margin);
           }),
           py::arg("camera"), py::arg("face_size"), py::arg("margin") = 0)
      .def_property_readonly(
          "faces",
          [](const cubemap::CubemapRemapper& r) {
            std::vector<std::string> names;
            for (cubemap::CubeFace f : r.faces()) names.emplace_back(cubemap::face_name(f));
            return names;
          },
          "names of the rendered faces (front, right, left, top, bottom, back)")
      .def(
          "remap",
          [](const cubemap::CubemapRemapper& r, const ByteArray& image) {
            cubemap::CubemapImages images;
            try {
              r.remap(mat_of(image), images);
            } catch (const std::invalid_argument& e) {
              throw py::value_error(e.what());
            }
            py::dict faces;
            for (cubemap::CubeFace f : r.faces())
              faces[py::str(std::string(cubemap::face_name(f)))] =
                  array_of(images.faces[cubemap::index_of(f)]);
            return faces;
          },
          py::arg("image"), "A dict of face name to face image (bilinear sampling).")
      .def(
          "remap_cross",
          [](const cubemap::CubemapRemapper& r, const ByteArray& image) {
            cv::Mat cross;
            try {
              r.remap_cross(mat_of(image), cross);
            } catch (const std::invalid_argument& e) {
              throw py::value_error(e.what());
            }
            return array_of(cross);
          },
          py::arg("image"), "The unfolded cross image (4W x 3W).")
      .def(
          "mask",
          [](const cubemap::CubemapRemapper& r, const std::string& face) {
            for (cubemap::CubeFace f : r.faces())
              if (cubemap::face_name(f) == face) return array_of(r.mask(f));
            throw py::value_error("face '" + face + "' is not rendered");
          },
          py::arg("face"), "A face's validity mask (255: the camera sees the ray).")
      .def("cross_mask",
           [](const cubemap::CubemapRemapper& r) { return array_of(r.cross_mask()); });

  m.def(
      "inlier_errors",
      [](const DoubleArray& rotation, const DoubleArray& translation, const DoubleArray& bearings1,
         const DoubleArray& bearings2, const std::string& metric, int face_size, double sigma_px,
         double chi2,
         const std::optional<py::array_t<int, py::array::c_style | py::array::forcecast>>& levels) {
        if (translation.size() != 3) throw py::value_error("translation must have 3 elements");
        const Eigen::Matrix3d r = matrix_of(rotation, "rotation");
        const Eigen::Vector3d t(translation.data()[0], translation.data()[1],
                                translation.data()[2]);
        const cubemap::EpipolarModel model =
            cubemap::epipolar_model_from_pose(cubemap::Rigid3d(Eigen::Quaterniond(r), t));
        const auto c = correspondences_of(bearings1, bearings2, levels);
        const auto test = cubemap::make_inlier_metric(metric_kind(metric), cube_faces(face_size),
                                                      threshold_of(sigma_px, chi2));
        DoubleArray errors = new_points(c.size(), 2);
        py::array_t<bool> inliers = new_flags(c.size());
        auto e = errors.mutable_unchecked<2>();
        auto ok = inliers.mutable_unchecked<1>();
        for (py::ssize_t i = 0; i < static_cast<py::ssize_t>(c.size()); ++i) {
          const cubemap::EpipolarErrors err = test->errors(model, c[i]);
          e(i, 0) = err.view1, e(i, 1) = err.view2;
          ok(i) = test->is_inlier(model, c[i]);
        }
        return py::make_tuple(errors, inliers);
      },
      py::arg("rotation"), py::arg("translation"), py::arg("bearings1"), py::arg("bearings2"),
      py::arg("metric") = "sin-theta", py::arg("face_size") = 650, py::arg("sigma_px") = 1.0,
      py::arg("chi2") = 3.84, py::arg("levels") = py::none(),
      "Errors (N, 2: view 1, view 2; an inlier has both <= chi2) and inlier flags of bearing "
      "correspondences (N, 3 each, measured on the cube faces of W = face_size) against the "
      "relative pose x2 = R x1 + t, by the named metric.");

  m.def(
      "estimate_essential",
      [](const DoubleArray& bearings1, const DoubleArray& bearings2, const std::string& metric,
         int face_size, double sigma_px, double chi2, uint64_t seed, int max_iterations,
         const std::string& solver, bool refine,
         const std::optional<py::array_t<int, py::array::c_style | py::array::forcecast>>& levels) {
        const auto c = correspondences_of(bearings1, bearings2, levels);
        const auto test = cubemap::make_inlier_metric(metric_kind(metric), cube_faces(face_size),
                                                      threshold_of(sigma_px, chi2));
        cubemap::EssentialRansacOptions options;
        options.ransac.seed = seed;
        options.ransac.max_iterations = max_iterations;
        options.refine = refine;
        if (solver == "nister")
          options.solver = cubemap::EssentialSolver::kNister5pt;
        else if (solver == "stewenius")
          options.solver = cubemap::EssentialSolver::kStewenius5pt;
        else if (solver == "eightpt")
          options.solver = cubemap::EssentialSolver::kEightPoint;
        else
          throw py::value_error("unknown solver '" + solver + "' (nister, stewenius, eightpt)");
        options.validate();
        const cubemap::EssentialResult result = cubemap::estimate_essential(c, *test, options);
        py::array_t<bool> inliers = new_flags(c.size());
        for (size_t i = 0; i < c.size(); ++i)
          inliers.mutable_at(static_cast<py::ssize_t>(i)) =
              i < result.inliers.size() && result.inliers[i];
        const cubemap::Rigid3d& pose = result.model.cam2_from_cam1;
        DoubleArray t({3});
        for (int k = 0; k < 3; ++k) t.mutable_at(k) = pose.translation(k);
        py::dict out;
        out["success"] = result.success;
        out["essential"] = array_of(result.model.essential);
        out["rotation"] = array_of(pose.rotation.toRotationMatrix());
        out["translation"] = t;
        out["inliers"] = inliers;
        out["iterations"] = result.stats.iterations;
        out["num_inliers"] = result.stats.num_inliers;
        return out;
      },
      py::arg("bearings1"), py::arg("bearings2"), py::arg("metric") = "sin-theta",
      py::arg("face_size") = 650, py::arg("sigma_px") = 1.0, py::arg("chi2") = 3.84,
      py::arg("seed") = 0, py::arg("max_iterations") = 10000, py::arg("solver") = "nister",
      py::arg("refine") = true, py::arg("levels") = py::none(),
      "Essential-matrix RANSAC (MSAC) on bearing correspondences with the named inlier metric, "
      "then refinement on the inliers. Returns a dict: success, essential, rotation and "
      "translation (|t| = 1, x2 = R x1 + t; the sample's decomposition), inliers, iterations, "
      "num_inliers.");
}
