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
#include "cubemap/camera_models/model_fitting.h"
#include "test_support/shared_data.h"

namespace cubemap {
namespace {

FitReport fit(const CameraModel& source, FitTarget target, const std::string& label,
              std::optional<CameraModel>* out = nullptr) {
  FitReport report;
  const CameraModel fitted = fit_camera_model(source, target, &report);
  std::cout << label << ": " << model_name(fitted) << " RMS " << report.rms_px << " px, max "
            << report.max_px << " px, within 0.1 px up to " << report.holds_up_to_deg
            << " deg of " << report.fitted_up_to_deg << " (" << report.rays << " rays), roll "
            << report.roll_deg << " deg\n";
  ::testing::Test::RecordProperty(label + "_rms_px", std::to_string(report.rms_px));
  ::testing::Test::RecordProperty(label + "_max_px", std::to_string(report.max_px));
  if (out) *out = fitted;
  return report;
}

TEST(ModelFitting, OcamCalibToKannalaBrandtAndTheOthers) {
  const CameraModel lafida = lafida_cam0_camera();
  const FitReport kb = fit(lafida, FitTarget::kKannalaBrandt, "lafida_to_kb");
  EXPECT_LT(kb.rms_px, 0.1);
  EXPECT_GT(kb.fitted_up_to_deg, 90.0);
  const FitReport ds = fit(lafida, FitTarget::kDoubleSphere, "lafida_to_ds");
  EXPECT_LT(ds.rms_px, 1.0);
  const FitReport eucm = fit(lafida, FitTarget::kExtendedUnified, "lafida_to_eucm");
  EXPECT_LT(eucm.rms_px, 1.0);
  const FitReport ucm = fit(lafida, FitTarget::kUnified, "lafida_to_ucm");
  EXPECT_LT(ucm.rms_px, 3.0);
  const FitReport ocam = fit(lafida, FitTarget::kOcam, "lafida_to_ocam");
  EXPECT_LT(ocam.rms_px, 0.1);
}

// A unified camera fitted to a unified camera gives its parameters back.
TEST(ModelFitting, UnifiedRecoversAKnownUnifiedCamera) {
  UnifiedModel known;
  known.fx = 310.0, known.fy = 305.0, known.cx = 380.0, known.cy = 236.0, known.xi = 1.3;
  known.width = 754, known.height = 480, known.max_angle = 100.0 * M_PI / 180.0;
  std::optional<CameraModel> fitted;
  const FitReport report = fit(known, FitTarget::kUnified, "ucm_to_ucm", &fitted);
  EXPECT_LT(report.rms_px, 1e-4);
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
  const FitReport report = fit(kb, FitTarget::kDoubleSphere, "tumvi_kb_to_ds", &fitted);
  const CameraModel ds = *fitted;
  EXPECT_LT(report.rms_px, 0.1);
  // The same camera as TUM-VI's own double sphere calibration (another set of parameters:
  // the model's xi, alpha and focal length trade off): within 1 px up to 90 degrees, as the
  // published KB and DS are.
  const auto published =
      std::get<DoubleSphereModel>(read_camera_model(data + "/calib/basalt/tumvi_512_ds_calib.json"));
  for (double theta = 0; theta <= 90; theta += 10) {
    const Eigen::Vector3d ray(std::sin(theta * M_PI / 180) * 0.6, std::sin(theta * M_PI / 180) * 0.8,
                              std::cos(theta * M_PI / 180));
    EXPECT_LT((std::get<DoubleSphereModel>(ds).project_unchecked(ray) -
               published.project_unchecked(ray)).norm(), 1.0) << theta;
  }
  const FitReport back = fit(ds, FitTarget::kKannalaBrandt, "tumvi_ds_to_kb");
  EXPECT_LT(back.rms_px, 0.1);
}

}  // namespace
}  // namespace cubemap
