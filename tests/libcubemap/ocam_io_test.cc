#include "cubemap/ocam_io.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "cubemap/builtin_cameras.h"
#include "cubemap/file_format_error.h"
#include "test_support/shared_data.h"

namespace cubemap {
namespace {

const char* kGoodTxt =
    "#polynomial coefficients for the DIRECT mapping function\n"
    "\n"
    "5 -209.2 0.0 0.0021374 -4.22e-06 1.7714e-08\n"
    "\n"
    "#polynomial coefficients for the inverse mapping function\n"
    "\n"
    "3 293.6 149.9 -10.4\n"
    "\n"
    "#center: \"row\" and \"column\", starting from 0 (C convention)\n"
    "\n"
    "243.49 392.21\n"
    "\n"
    "#affine parameters \"c\", \"d\", \"e\"\n"
    "\n"
    "0.9996 -0.0035 0.0039\n"
    "\n"
    "#image size: \"height\" and \"width\"\n"
    "\n"
    "480 754\n";

// Parses `text` and returns the FileFormatError's message (empty when it parses).
std::string parse_error(const std::string& text) {
  std::istringstream in(text);
  try {
    parse_ocam_calib_txt(in, "calib_results.txt");
  } catch (const FileFormatError& e) {
    return e.what();
  }
  return "";
}

std::string replace_line(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  return text.replace(pos, from.size(), to);
}

TEST(OcamCalibTxt, ConvertsFramesOnce) {
  std::istringstream in(kGoodTxt);
  const OcamParams p = parse_ocam_calib_txt(in, "calib_results.txt");
  EXPECT_EQ(p.width, 754);
  EXPECT_EQ(p.height, 480);
  EXPECT_DOUBLE_EQ(p.center.x(), 392.21);        // column
  EXPECT_DOUBLE_EQ(p.center.y(), 243.49);        // row
  EXPECT_DOUBLE_EQ(p.unproject_poly[0], 209.2);  // z forward is -pol
  EXPECT_DOUBLE_EQ(p.project_poly[1], -149.9);   // invpol in -theta
  EXPECT_DOUBLE_EQ(p.project_poly[2], -10.4);
  EXPECT_DOUBLE_EQ(p.affine(0, 0), 1.0);
  EXPECT_DOUBLE_EQ(p.affine(0, 1), 0.0039);   // e
  EXPECT_DOUBLE_EQ(p.affine(1, 0), -0.0035);  // d
  EXPECT_DOUBLE_EQ(p.affine(1, 1), 0.9996);   // c
}

TEST(OcamCalibTxt, MalformedFilesNameFileLineAndProblem) {
  EXPECT_EQ(parse_error(kGoodTxt), "");
  EXPECT_EQ(
      parse_error(replace_line(kGoodTxt, "480 754\n", "")),
      "calib_results.txt:18: missing section 'image size (height width)' (the file ends here)");
  EXPECT_EQ(parse_error(replace_line(kGoodTxt, "3 293.6 149.9 -10.4", "4 293.6 149.9 -10.4")),
            "calib_results.txt:7: inverse polynomial (invpol): expected 4 coefficients after the "
            "count, found 3");
  EXPECT_EQ(parse_error(replace_line(kGoodTxt, "0.0021374", "0.00x21")),
            "calib_results.txt:3: direct polynomial (pol): '0.00x21' is not a number");
  EXPECT_EQ(parse_error(replace_line(kGoodTxt, "480 754", "0 754")),
            "calib_results.txt:19: image size must be positive whole numbers up to 100000, got "
            "width 754 and height 0");
  EXPECT_EQ(parse_error(replace_line(kGoodTxt, "480 754", "480 -754")),
            "calib_results.txt:19: image size must be positive whole numbers up to 100000, got "
            "width -754 and height 480");
  // Found by the ocam_calib_txt fuzzer: a side too large for an int (UBSan: the conversion).
  EXPECT_EQ(parse_error(replace_line(kGoodTxt, "480 754", "480 750800000000000")),
            "calib_results.txt:19: image size must be positive whole numbers up to 100000, got "
            "width 7.508e+14 and height 480");
  EXPECT_EQ(parse_error(replace_line(kGoodTxt, "0.9996 -0.0035 0.0039", "1.0 2.0 0.5")),
            "calib_results.txt:15: affine parameters (c d e): degenerate, c - d*e = 0");
  EXPECT_EQ(parse_error(replace_line(kGoodTxt, "243.49 392.21", "243.49")),
            "calib_results.txt:11: centre (row column): expected 2 numbers, found 1");
  EXPECT_EQ(parse_error(std::string(kGoodTxt) + "1 2 3\n"),
            "calib_results.txt:20: unexpected data after the image size");
  EXPECT_EQ(parse_error(""),
            "calib_results.txt: missing section 'direct polynomial (pol)' (the file ends here)");
}

TEST(OcamCalibTxt, MissingFileAndModelErrorsNameTheFile) {
  try {
    read_ocam_model("/nonexistent/calib_results.txt");
    FAIL();
  } catch (const FileFormatError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/calib_results.txt: cannot open the camera file");
  }
}

TEST(OcamCalibTxt, OptionalFieldOfViewComment) {
  std::istringstream good(std::string(kGoodTxt) + "#field of view (degrees): 185\n");
  EXPECT_NEAR(parse_ocam_calib_txt(good, "c.txt").max_angle, 92.5 * M_PI / 180.0, 1e-12);
  EXPECT_EQ(parse_error(std::string(kGoodTxt) + "#field of view (degrees): wide\n"),
            "calib_results.txt:20: field of view: expected one number of degrees in (0, 360]");
}

TEST(OcamCalibTxt, WithoutInversePolynomialGetsAFittedOne) {
  const std::string path = ::testing::TempDir() + "/no_invpol.txt";
  std::ofstream(path) << replace_line(kGoodTxt, "3 293.6 149.9 -10.4", "0");
  const OcamModel model = read_ocam_model(path, 190.0);
  EXPECT_TRUE(model.inverse_poly_was_fitted());
  EXPECT_LT(model.inverse_poly_max_error_px(), 0.01);
}

TEST(OcamCalibTxt, WriteThenReadGivesTheSameCamera) {
  const OcamModel model = lafida_cam0_camera();
  std::stringstream text;
  write_ocam_calib_txt(model, text);
  const OcamParams back = parse_ocam_calib_txt(text, "written");
  EXPECT_LT((back.center - model.params().center).norm(), 1e-9);
  EXPECT_LT((back.affine - model.params().affine).norm(), 1e-12);
  EXPECT_NEAR(back.max_angle, model.max_angle(), 1e-12);  // kept in the comment line
  ASSERT_EQ(back.project_poly.size(), model.params().project_poly.size());
  for (size_t i = 0; i < back.project_poly.size(); ++i) {
    EXPECT_NEAR(back.project_poly[i], model.params().project_poly[i], 1e-12);
  }
}

TEST(OcamCalibTxt, SharedFilesParse) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  const OcamModel ladybug = read_ocam_model(data + "/calib/ladybug_fisheye.txt");
  EXPECT_EQ(ladybug.width(), 1024);
  EXPECT_EQ(ladybug.height(), 768);
  EXPECT_DOUBLE_EQ(ladybug.params().center.x(), 505.480427);
  const OcamModel lafida = read_ocam_model(data + "/calib/lafida_cam0.txt", 190.0);
  const OcamModel builtin = lafida_cam0_camera();
  EXPECT_LT((lafida.params().center - builtin.params().center).norm(), 1e-12);
  EXPECT_EQ(lafida.fov_degrees(), builtin.fov_degrees());
}

TEST(CubemapSlamYaml, ReadsColumnRowOrderAndFov) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  const OcamModel yaml = read_ocam_model(data + "/calib/lafida_cam0_cubemapslam.yaml");
  const OcamModel txt = read_ocam_model(data + "/calib/lafida_cam0.txt", 190.0);
  EXPECT_EQ(yaml.width(), 754);
  EXPECT_EQ(yaml.height(), 480);
  EXPECT_NEAR(yaml.fov_degrees(), 190.0, 1e-9);
  EXPECT_LT((yaml.params().center - txt.params().center).norm(), 1e-9);
  // The affine matrix acts on (column, row) there: the cameras differ by about |e - d| * rho,
  // 0.0073 * rho, which reaches 2.4 px at the edge of the 190-degree circle.
  double worst = 0.0;
  for (double v = 10; v < 470; v += 20) {
    for (double u = 10; u < 744; u += 20) {
      const Eigen::Vector3d ray = txt.unproject(Eigen::Vector2d(u, v));
      if (!txt.in_field_of_view(ray)) continue;
      worst = std::max(worst, (yaml.project_unchecked(ray) - Eigen::Vector2d(u, v)).norm());
    }
  }
  EXPECT_GT(worst, 1.0);
  EXPECT_LT(worst, 2.5);
}

TEST(CubemapSlamYaml, BadValuesNameTheKeyAndLine) {
  const std::string good =
      "%YAML:1.0\nCamera.Iw: 754\nCamera.Ih: 480\nCamera.a0: -209.2\nCamera.a1: 0.0\n"
      "Camera.a2: 0.0021374\nCamera.c: 1\nCamera.d: 0\nCamera.e: 0\nCamera.u0: 392\n"
      "Camera.v0: 243\nCamera.fov: 190\n";
  EXPECT_NO_THROW(parse_cubemapslam_yaml(good, "cam.yaml"));
  auto error = [](const std::string& text) {
    try {
      parse_cubemapslam_yaml(text, "cam.yaml");
    } catch (const FileFormatError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error(replace_line(good, "Camera.u0: 392", "Camera.u0: left")),
            "cam.yaml:10: key 'Camera.u0': expected a number, got 'left'");
  EXPECT_EQ(error(replace_line(good, "Camera.v0: 243\n", "")),
            "cam.yaml: key 'Camera.v0': missing");
  EXPECT_EQ(error(replace_line(good, "Camera.Ih: 480", "Camera.Ih: -480")),
            "cam.yaml:3: image size must be positive whole numbers up to 100000, got width 754 and "
            "height -480");
  EXPECT_EQ(error(replace_line(good, "Camera.fov: 190", "Camera.fov: 0")),
            "cam.yaml:12: key 'Camera.fov': must lie in (0, 360] degrees");
  EXPECT_EQ(error(good + "Camera.u0: 1\n"),
            "cam.yaml:13: key 'Camera.u0' given again (first on line 10)");
}

}  // namespace
}  // namespace cubemap
