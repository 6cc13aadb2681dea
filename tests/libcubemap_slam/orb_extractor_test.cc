#include "cubemap_slam/features/orb_extractor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/synth/builtin_rigs.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"

namespace cubemap_slam {
namespace {

class OrbExtractorTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    camera_ = new cubemap::OcamModel(cubemap::lafida_cam0_camera());
    const synth::Scenario scenario = synth::make_scenario(synth::ScenarioKind::kRoom, 2, false);
    const synth::FisheyeRenderer renderer(*camera_);
    frame_ = new cv::Mat(renderer.render(
        *scenario.scene, [&](double t) { return scenario.path->world_from_cam(t); }, 1.0, 1.0f, 1));
  }
  static void TearDownTestSuite() {
    delete camera_;
    delete frame_;
  }
  static cubemap::OcamModel* camera_;
  static cv::Mat* frame_;
};
cubemap::OcamModel* OrbExtractorTest::camera_ = nullptr;
cv::Mat* OrbExtractorTest::frame_ = nullptr;

TEST_F(OrbExtractorTest, KeypointsStayInsideOwnRegionsOnValidPixelsAndSpreadByArea) {
  const Rig rig = Rig::cube(*camera_, 400, 24);
  EXPECT_EQ(rig.active_faces().size(), 5u);
  OrbOptions options;
  options.num_features = 1500;
  const OrbExtractor extractor(rig, options);
  RigImages images;
  rig.render(*frame_, images);
  const FrameFeatures features = extractor.extract(images);
  EXPECT_GT(features.size(), 0.8 * options.num_features);
  EXPECT_LE(features.size(), static_cast<size_t>(options.num_features) + 5);
  EXPECT_EQ(features.descriptors().rows, static_cast<int>(features.size()));
  std::array<int, 6> per_face{};
  for (const FaceKeypoint& k : features.keypoints()) {
    ASSERT_TRUE(rig.is_active(k.face));
    ++per_face[k.face];
    EXPECT_GE(k.pixel.x(), 0.0);
    EXPECT_LT(k.pixel.x(), 400.0);
    EXPECT_GE(k.pixel.y(), 0.0);
    EXPECT_LT(k.pixel.y(), 400.0);
    const cv::Mat mask = rig.mask(k.face);
    EXPECT_EQ(
        mask.at<uint8_t>(static_cast<int>(k.pixel.y() + 24), static_cast<int>(k.pixel.x() + 24)),
        255);
    EXPECT_LT((k.bearing - rig.faces()[k.face].unproject(k.pixel)).norm(), 1e-12);
    // The face of the largest axis, except on the seam itself (a tie the two faces share).
    const bool on_seam = k.pixel.x() < 1e-9 || k.pixel.y() < 1e-9;
    if (!on_seam) {
      EXPECT_EQ(rig.locate(k.bearing)->face, k.face);
    }
  }
  // The front face is whole, the side faces partly valid: it gets the largest share.
  for (int f = 1; f < 5; ++f) {
    EXPECT_GT(per_face[0], per_face[f]);
    EXPECT_GT(per_face[f], 20) << "face " << f;
  }
  // Spread: no 40 x 40 px block of the front face holds more than 5 % of its corners.
  std::map<int, int> blocks;
  for (const FaceKeypoint& k : features.keypoints()) {
    if (k.face == 0)
      ++blocks[static_cast<int>(k.pixel.y() / 40) * 100 + static_cast<int>(k.pixel.x() / 40)];
  }
  for (const auto& [block, count] : blocks) EXPECT_LT(count, 0.05 * per_face[0]);
  // Several pyramid levels.
  std::set<int> levels;
  for (const FaceKeypoint& k : features.keypoints()) levels.insert(k.level);
  EXPECT_GE(levels.size(), 5u);
}

TEST_F(OrbExtractorTest, SearchByBearingFindsKeypointsAcrossSeams) {
  const Rig rig = Rig::cube(*camera_, 400, 24);
  const OrbExtractor extractor(rig);
  RigImages images;
  rig.render(*frame_, images);
  const FrameFeatures features = extractor.extract(images);
  int near_seam = 0;
  for (size_t i = 0; i < features.size(); ++i) {
    const FaceKeypoint& k = features.keypoints()[i];
    const auto found = search_by_bearing(rig, features, k.bearing, 1.0);
    EXPECT_NE(std::find(found.begin(), found.end(), i), found.end());
    // A keypoint within 4 px of its face's right edge is found from a bearing 6 px across
    // the seam, in the neighbouring face.
    if (k.face == 0 && k.pixel.x() > 396.0) {
      const Eigen::Vector3d across = rig.faces()[0].unproject(k.pixel + Eigen::Vector2d(8.0, 0.0));
      ASSERT_EQ(rig.locate(across)->face, cubemap::index_of(cubemap::CubeFace::kRight));
      const auto around = search_by_bearing(rig, features, across, 10.0);
      EXPECT_NE(std::find(around.begin(), around.end(), i), around.end());
      ++near_seam;
    }
  }
  EXPECT_GT(near_seam, 0);
}

TEST_F(OrbExtractorTest, RectifiedRigHasOneFace) {
  const Rig rig = Rig::rectified(*camera_, 100.0, 200.0, 24);
  ASSERT_EQ(rig.active_faces().size(), 1u);
  EXPECT_EQ(rig.faces()[0].width, 477);
  const OrbExtractor extractor(rig);
  RigImages images;
  rig.render(*frame_, images);
  const FrameFeatures features = extractor.extract(images);
  EXPECT_GT(features.size(), 1000u);
  EXPECT_FALSE(rig.locate(Eigen::Vector3d(1, 0, 0)));  // 90 degrees off: outside the view
}

// The cube directions a rig's faces look along: a fisheye beyond 180 degrees has five faces
// (all but the one behind it); a second one back to back adds the sixth, a forward pair none.
TEST(CubeDirections, CountsWhatTheRigsFacesLookAlong) {
  const cubemap::CameraRig dual = *synth::builtin_rig("dual360");
  const Rig faces = Rig::cube(dual.cameras[0].camera, 128, 8);
  ASSERT_EQ(faces.active_faces().size(), 5u);
  const unsigned front = cube_directions(faces);
  EXPECT_EQ(front, 0b011111u);                                            // +x -x +y -y +z: not -z
  EXPECT_EQ(cube_directions(faces, dual.cam_from_cam(1, 0)), 0b101111u);  // not +z
  const cubemap::CameraRig stereo = *synth::builtin_rig("stereo");
  EXPECT_EQ(cube_directions(faces, stereo.cam_from_cam(1, 0)), front);
}

TEST(DescriptorMatching, HammingAndRotationConsistency) {
  uint8_t a[32] = {0}, b[32] = {0};
  b[3] = 0xff;
  b[31] = 0x01;
  EXPECT_EQ(hamming_distance(a, a), 0);
  EXPECT_EQ(hamming_distance(a, b), 9);
  std::vector<float> changes(100, 5.0f);
  changes[7] = 180.0f;
  changes[8] = 270.0f;
  const std::vector<char> keep = rotation_consistent(changes);
  EXPECT_TRUE(keep[0]);
  EXPECT_FALSE(keep[7]);
  EXPECT_FALSE(keep[8]);
}

// The grid's radius search finds exactly what a scan of every keypoint finds, for faces
// with 16-pixel cells and for faces so large that the cells are wider, and for query pixels
// off the face or not finite.
TEST(FrameFeatures, RadiusSearchFindsWhatAFullScanFinds) {
  std::mt19937 rng(7);
  for (const int face_size : {100, 700, 5000}) {
    std::uniform_real_distribution<double> coordinate(-5.0, face_size + 5.0);
    std::vector<FaceKeypoint> keypoints(3000);
    for (size_t i = 0; i < keypoints.size(); ++i) {
      keypoints[i].face = static_cast<int>(i % 3);
      keypoints[i].level = static_cast<int>(i % 4);
      const double x = coordinate(rng);
      const double y = coordinate(rng);
      keypoints[i].pixel = Eigen::Vector2d(x, y);
    }
    const FrameFeatures features(keypoints, cv::Mat(3000, 32, CV_8UC1, cv::Scalar(0)), 3,
                                 face_size);
    for (int query = 0; query < 200; ++query) {
      const int face = query % 3;
      const double x = coordinate(rng);
      const double y = coordinate(rng);
      const Eigen::Vector2d pixel(x, y);
      const double radius = query % 2 ? 8.0 : 0.1 * face_size;
      std::vector<size_t> expected;
      for (size_t i = 0; i < keypoints.size(); ++i)
        if (keypoints[i].face == face && keypoints[i].level >= 1 && keypoints[i].level <= 2 &&
            (keypoints[i].pixel - pixel).squaredNorm() <= radius * radius)
          expected.push_back(i);
      std::vector<size_t> found = features.in_radius(face, pixel, radius, 1, 2);
      std::sort(found.begin(), found.end());
      EXPECT_EQ(found, expected) << "face size " << face_size << ", query " << query;
    }
    EXPECT_TRUE(features.in_radius(0, Eigen::Vector2d(-1e300, 1e300), 5.0).empty());
    EXPECT_TRUE(features.in_radius(0, Eigen::Vector2d(NAN, 10.0), 5.0).empty());
    EXPECT_TRUE(features.in_radius(3, Eigen::Vector2d(10.0, 10.0), 5.0).empty());
    EXPECT_EQ(
        features.in_radius(0, Eigen::Vector2d(0.5 * face_size, 0.5 * face_size), 1e300).size(),
        1000u);
  }
}

}  // namespace
}  // namespace cubemap_slam
