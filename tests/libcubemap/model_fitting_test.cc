// Conversions between camera models on the shared calibrations: OCamCalib to Kannala-Brandt,
// Kannala-Brandt to double sphere (the goals of issue 14: 0.1 px RMS or better), and the
// others, with what each reports.
#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <optional>
#include <string>

#include "cubemap/builtin_cameras.h"
#include "cubemap/camera_models/camera_file.h"
#include "cubemap/camera_models/model_comparison.h"
#include "cubemap/camera_models/model_fitting.h"
#include "test_support/shared_data.h"

namespace cubemap {
namespace {

struct Fit {
  FitReport report;  ///< what the fitter says of itself
  /// The written file, read back and compared with the source pixel by pixel (compare_cameras):
  /// a check of the fit and of the file that does not trust the fitter's own figures.
  CameraComparison written;
};

Fit fit(const CameraModel& source, FitTarget target, const std::string& label,
        std::optional<CameraModel>* out = nullptr) {
  Fit f;
  const CameraModel fitted = fit_camera_model(source, target, &f.report);
  const CameraModel read_back = parse_camera_models(camera_file_text(fitted), label).at(0);
  f.written = compare_cameras(source, read_back);
  const FitReport& report = f.report;
  std::cout << label << ": " << model_name(fitted) << " RMS " << report.rms_px << " px, max "
            << report.max_px << " px, within 0.1 px up to " << report.holds_up_to_deg << " deg of "
            << report.fitted_up_to_deg << " (" << report.rays << " rays), roll " << report.roll_deg
            << " deg; the written file: RMS " << f.written.rms_px << " px, max " << f.written.max_px
            << " px over " << f.written.pixels << " pixels up to " << f.written.up_to_deg
            << " deg, roll " << f.written.roll_deg << " deg\n";
  ::testing::Test::RecordProperty(label + "_rms_px", std::to_string(report.rms_px));
  ::testing::Test::RecordProperty(label + "_max_px", std::to_string(report.max_px));
  ::testing::Test::RecordProperty(label + "_written_rms_px", std::to_string(f.written.rms_px));
  if (out) *out = fitted;
  return f;
}

TEST(ModelFitting, OcamCalibToKannalaBrandtAndTheOthers) {
  const CameraModel lafida = lafida_cam0_camera();
  const Fit kb = fit(lafida, FitTarget::kKannalaBrandt, "lafida_to_kb");
  // Bounds at most 3x the RMS measured (beside each: the fitter's own, the written file's).
  EXPECT_LT(kb.report.rms_px, 0.1);       // 0.063
  EXPECT_LT(kb.written.rms_px, 0.1);      // 0.061
  EXPECT_GT(kb.written.up_to_deg, 94.0);  // the whole 190 deg lens compared
  EXPECT_NEAR(kb.written.roll_deg, kb.report.roll_deg, 0.01);
  EXPECT_GT(kb.report.fitted_up_to_deg, 90.0);
  const Fit ds = fit(lafida, FitTarget::kDoubleSphere, "lafida_to_ds");
  EXPECT_LT(ds.report.rms_px, 1.0);   // 0.37
  EXPECT_LT(ds.written.rms_px, 1.0);  // 0.45
  const Fit eucm = fit(lafida, FitTarget::kExtendedUnified, "lafida_to_eucm");
  EXPECT_LT(eucm.report.rms_px, 0.9);   // 0.34
  EXPECT_LT(eucm.written.rms_px, 1.0);  // 0.37
  const Fit ucm = fit(lafida, FitTarget::kUnified, "lafida_to_ucm");
  EXPECT_LT(ucm.report.rms_px, 2.5);   // 0.94
  EXPECT_LT(ucm.written.rms_px, 2.5);  // 0.95
  const Fit ocam = fit(lafida, FitTarget::kOcam, "lafida_to_ocam");
  EXPECT_LT(ocam.report.rms_px, 0.003);   // 0.0010
  EXPECT_LT(ocam.written.rms_px, 0.002);  // 0.00067
  EXPECT_GT(ocam.written.up_to_deg, 94.0);
}

// A unified camera fitted to a unified camera gives its parameters back.
TEST(ModelFitting, UnifiedRecoversAKnownUnifiedCamera) {
  UnifiedModel known;
  known.fx = 310.0, known.fy = 305.0, known.cx = 380.0, known.cy = 236.0, known.xi = 1.3;
  known.width = 754, known.height = 480, known.max_angle = 100.0 * M_PI / 180.0;
  std::optional<CameraModel> fitted;
  const Fit result = fit(known, FitTarget::kUnified, "ucm_to_ucm", &fitted);
  EXPECT_LT(result.report.rms_px, 1e-9);   // 0
  EXPECT_LT(result.written.rms_px, 1e-9);  // 2e-14
  const auto& m = std::get<UnifiedModel>(*fitted);
  EXPECT_NEAR(m.xi, 1.3, 1e-5);
  EXPECT_NEAR(m.fx, 310.0, 1e-3);
  EXPECT_NEAR(m.cy, 236.0, 1e-3);
  EXPECT_NEAR(field_of_view_half_angle(*fitted), field_of_view_half_angle(known), 1e-12);
}

TEST(ModelFitting, KannalaBrandtToDoubleSphereOnTumVi) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  const CameraModel kb = read_camera_model(data + "/calib/tumvi_512_kalibr_equidistant.yaml");
  std::optional<CameraModel> fitted;
  const Fit result = fit(kb, FitTarget::kDoubleSphere, "tumvi_kb_to_ds", &fitted);
  const CameraModel ds = *fitted;
  EXPECT_LT(result.report.rms_px, 0.1);   // 0.077
  EXPECT_LT(result.written.rms_px, 0.1);  // 0.084
  // The same camera as TUM-VI's own double sphere calibration (another set of parameters:
  // the model's xi, alpha and focal length trade off): within 1 px up to 90 degrees, as the
  // published KB and DS are.
  const auto published = std::get<DoubleSphereModel>(
      read_camera_model(data + "/calib/basalt/tumvi_512_ds_calib.json"));
  for (double theta = 0; theta <= 90; theta += 10) {
    const Eigen::Vector3d ray(std::sin(theta * M_PI / 180) * 0.6,
                              std::sin(theta * M_PI / 180) * 0.8, std::cos(theta * M_PI / 180));
    EXPECT_LT(
        (std::get<DoubleSphereModel>(ds).project_unchecked(ray) - published.project_unchecked(ray))
            .norm(),
        1.0)
        << theta;
  }
  const Fit back = fit(ds, FitTarget::kKannalaBrandt, "tumvi_ds_to_kb");
  EXPECT_LT(back.report.rms_px, 0.002);   // 0.00073
  EXPECT_LT(back.written.rms_px, 0.002);  // 0.00081
}

}  // namespace
}  // namespace cubemap
