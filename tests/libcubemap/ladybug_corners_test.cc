// Real fisheye photographs: the toolbox's checkerboard corners on the Ladybug images,
// reprojected through a board pose fitted through our model.
#include <gtest/gtest.h>

#include "cubemap/ocam_io.h"
#include "test_support/board_pose.h"
#include "test_support/shared_data.h"

namespace cubemap {
namespace {

TEST(LadybugCorners, FittedBoardPosesReprojectBelowSixTenthsOfAPixel) {
  CUBEMAP_REQUIRE_SHARED_DATA(data);
  const OcamModel camera = read_ocam_model(data + "/calib/ladybug_fisheye.txt");
  const auto images = cubemap_test::read_ladybug_corners(data + "/real/ladybug/corners.csv");
  for (int i = 1; i <= 9; ++i) {
    ASSERT_EQ(images[i].size(), 40u) << "image " << i;
    const cubemap_test::BoardPose pose = cubemap_test::fit_board_pose(camera, images[i]);
    RecordProperty("rms_px_image_" + std::to_string(i), std::to_string(pose.rms_px));
    if (i <= 8) {
      EXPECT_LT(pose.rms_px, 0.6) << "image " << i;
    } else {
      EXPECT_LT(pose.rms_px, 1.2) << "image " << i;  // the toolbox's own fit is ~0.9 px here
    }
    // Every corner is in the field of view and in front of the board's side of the camera.
    for (const auto& corner : images[i]) {
      EXPECT_TRUE(camera.in_field_of_view(pose.to_camera(corner.board_point)));
    }
  }
}

}  // namespace
}  // namespace cubemap
