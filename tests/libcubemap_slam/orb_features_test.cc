// Our ORB pieces against OpenCV's ORB on the same level images: the probed test pattern, the
// smoothing, orientation, descriptors and corners; the quadtree spread; the pyramid's
// coordinates.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

#include "cubemap/builtin_cameras.h"
#include "cubemap_slam/features/face_pyramid.h"
#include "cubemap_slam/features/orb_descriptor.h"
#include "cubemap_slam/features/orb_extractor.h"
#include "cubemap_slam/features/orb_pattern.h"
#include "cubemap_slam/features/quadtree_spread.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"

namespace cubemap_slam {
namespace {

constexpr int kMargin = 24;

// The front face (padded) of a rendered room frame: a level-0 image with real texture.
const cv::Mat& face_image() {
  static const cv::Mat image = [] {
    const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
    const synth::Scenario s = synth::make_scenario(synth::ScenarioKind::kRoom, 2, false);
    const cv::Mat fisheye = synth::FisheyeRenderer(camera).render(
        *s.scene, [&](double t) { return s.path->world_from_cam(t); }, 1.0, 1.0f, 1);
    const Rig rig = Rig::cube(camera, 400, kMargin);
    RigImages images;
    rig.render(fisheye, images);
    return images.faces[0].clone();
  }();
  return image;
}

double angle_difference(double a, double b) {
  const double d = std::fmod(std::abs(a - b), 360.0);
  return std::min(d, 360.0 - d);
}

TEST(OrbPattern, ReproducesOpenCvBitForBitWithOpenCvSmoothing) {
  const OrbPattern& pattern = orb_pattern();
  // Every test is two distinct points within ORB's 31 x 31 patch.
  for (const OrbTestPair& t : pattern) {
    EXPECT_TRUE(t.x1 != t.x2 || t.y1 != t.y2);
    for (int c : {t.x1, t.y1, t.x2, t.y2}) EXPECT_LE(std::abs(c), 15);
  }
  // On a rendered face at several angles, smoothed the way OpenCV's ORB smooths (a region of
  // a bordered image), describe_orb gives OpenCV's descriptor.
  const cv::Mat& image = face_image();
  cv::Mat bordered;
  cv::copyMakeBorder(image, bordered, 8, 8, 8, 8, cv::BORDER_REFLECT_101);
  cv::Mat smoothed = bordered(cv::Rect(8, 8, image.cols, image.rows));
  cv::GaussianBlur(smoothed, smoothed, cv::Size(7, 7), 2.0, 2.0, cv::BORDER_REFLECT_101);
  std::vector<cv::KeyPoint> keypoints;
  std::mt19937 random(3);
  for (int i = 0; i < 200; ++i) {
    keypoints.emplace_back(static_cast<float>(60 + random() % 320),
                           static_cast<float>(60 + random() % 320), 31.0f,
                           static_cast<float>(random() % 3600) / 10.0f, 1.0f, 0);
  }
  cv::Mat expected;
  cv::ORB::create(10, 1.2f, 1)->compute(image, keypoints, expected);
  ASSERT_EQ(keypoints.size(), 200u);
  int differing = 0;
  for (size_t i = 0; i < keypoints.size(); ++i) {
    uint8_t ours[32];
    describe_orb(smoothed, keypoints[i].pt.x, keypoints[i].pt.y, keypoints[i].angle, pattern, ours);
    differing += hamming_distance(ours, expected.ptr<uint8_t>(static_cast<int>(i)));
  }
  // Float rounding of a turned offset may differ in the last place on a few tests.
  EXPECT_LT(differing, 0.001 * 256 * 200);
}

TEST(OrbDescriptor, SmoothingIsOpenCvsGaussianToOneLevel) {
  const cv::Mat& image = face_image();
  cv::Mat ours, theirs, difference;
  smooth_for_descriptors(image, ours);
  cv::GaussianBlur(image, theirs, cv::Size(7, 7), 2.0, 2.0, cv::BORDER_REFLECT_101);
  cv::absdiff(ours, theirs, difference);
  double largest = 0.0;
  cv::minMaxLoc(difference, nullptr, &largest);
  EXPECT_LE(largest, 1.0);
  EXPECT_LT(cv::countNonZero(difference), 0.15 * image.total());
}

// OpenCV's ORB detections (one level, FAST score: no Harris re-ranking) give corners with
// OpenCV's orientations; ours at the same pixels must agree.
struct OpenCvDetections {
  std::vector<cv::KeyPoint> keypoints;
  cv::Mat descriptors;
};
const OpenCvDetections& opencv_detections() {
  static const OpenCvDetections detections = [] {
    OpenCvDetections d;
    cv::ORB::create(1000, 1.2f, 1, 31, 0, 2, cv::ORB::FAST_SCORE, 31, 20)
        ->detectAndCompute(face_image(), cv::noArray(), d.keypoints, d.descriptors);
    return d;
  }();
  return detections;
}

TEST(OrbDescriptor, OrientationMatchesOpenCvsOrb) {
  const OpenCvDetections& cv_orb = opencv_detections();
  ASSERT_GT(cv_orb.keypoints.size(), 500u);
  int close = 0;
  double worst = 0.0;
  for (const cv::KeyPoint& k : cv_orb.keypoints) {
    const float ours =
        intensity_centroid_angle(face_image(), static_cast<int>(k.pt.x), static_cast<int>(k.pt.y));
    const double d = angle_difference(ours, k.angle);
    worst = std::max(worst, d);
    if (d < 1.0) ++close;
  }
  // The same centroid over a disc drawn slightly differently at its rim.
  EXPECT_GT(close, 0.95 * cv_orb.keypoints.size());
  EXPECT_LT(worst, 10.0);
}

TEST(OrbDescriptor, DescriptorsMatchOpenCvsOrbForTheSameKeypoint) {
  const OpenCvDetections& cv_orb = opencv_detections();
  cv::Mat smoothed;
  smooth_for_descriptors(face_image(), smoothed);
  const RotatedOrbPattern rotated(orb_pattern());
  long differing = 0;
  std::vector<int> per_keypoint;
  for (size_t i = 0; i < cv_orb.keypoints.size(); ++i) {
    const cv::KeyPoint& k = cv_orb.keypoints[i];
    uint8_t ours[32];
    rotated.describe(smoothed, static_cast<int>(k.pt.x), static_cast<int>(k.pt.y), k.angle, ours);
    const int d = hamming_distance(ours, cv_orb.descriptors.ptr<uint8_t>(static_cast<int>(i)));
    differing += d;
    per_keypoint.push_back(d);
  }
  const double share = static_cast<double>(differing) / (256.0 * cv_orb.keypoints.size());
  EXPECT_LT(share, 0.03) << "bits differing";
  std::sort(per_keypoint.begin(), per_keypoint.end());
  EXPECT_LT(per_keypoint[per_keypoint.size() * 95 / 100], 20);  // 95 % within 20 of 256 bits
}

TEST(OrbExtractorAgainstOpenCv, Level0KeypointsAreFastCornersWithOpenCvsDescriptors) {
  const cubemap::OcamModel camera = cubemap::lafida_cam0_camera();
  const Rig rig = Rig::cube(camera, 400, kMargin);
  const OrbExtractor extractor(rig);
  const synth::Scenario s = synth::make_scenario(synth::ScenarioKind::kRoom, 2, false);
  const cv::Mat fisheye = synth::FisheyeRenderer(camera).render(
      *s.scene, [&](double t) { return s.path->world_from_cam(t); }, 1.0, 1.0f, 1);
  RigImages images;
  rig.render(fisheye, images);
  const FrameFeatures features = extractor.extract(images);
  const cv::Ptr<cv::ORB> orb = cv::ORB::create(10, 1.2f, 1);
  int level0 = 0, corner = 0;
  long differing = 0;
  for (size_t i = 0; i < features.size(); ++i) {
    const FaceKeypoint& k = features.keypoints()[i];
    if (k.level != 0) continue;
    const cv::Mat& face = images.faces[k.face];
    const int x = static_cast<int>(std::lround(k.pixel.x())) + kMargin;
    const int y = static_cast<int>(std::lround(k.pixel.y())) + kMargin;
    // OpenCV's ORB describes nothing within 31 px of an image's border.
    if (std::min({x, y, face.cols - 1 - x, face.rows - 1 - y}) <= 31) continue;
    ++level0;
    // A FAST corner (lower threshold) of the face image at that pixel.
    std::vector<cv::KeyPoint> around;
    cv::FAST(face(cv::Rect(x - 4, y - 4, 9, 9)), around, 7, true);
    for (const cv::KeyPoint& a : around)
      if (static_cast<int>(a.pt.x) == 4 && static_cast<int>(a.pt.y) == 4) ++corner;
    // OpenCV's descriptor there with our orientation.
    std::vector<cv::KeyPoint> one{
        cv::KeyPoint(static_cast<float>(x), static_cast<float>(y), 31.0f, k.angle, 1.0f, 0)};
    cv::Mat descriptor;
    orb->compute(face, one, descriptor);
    ASSERT_EQ(one.size(), 1u);
    differing += hamming_distance(descriptor.ptr<uint8_t>(0), features.descriptor(i));
  }
  ASSERT_GT(level0, 200);
  // FAST on a 9 x 9 window misses a corner whose non-maximum suppression saw a neighbour
  // outside it; nearly all are there.
  EXPECT_GT(corner, 0.95 * level0);
  EXPECT_LT(static_cast<double>(differing) / (256.0 * level0), 0.03);
}

TEST(QuadtreeSpread, KeepsTheStrongestPerCellAndSpreadsOverTheArea) {
  std::vector<Corner> corners;
  // A dense cluster in the top-left quarter and one corner in each other quarter.
  for (int i = 0; i < 100; ++i) corners.push_back({5 + i % 10, 5 + i / 10, static_cast<float>(i)});
  corners.push_back({70, 10, 1.0f});
  corners.push_back({10, 70, 2.0f});
  corners.push_back({70, 70, 3.0f});
  const cv::Rect area(0, 0, 100, 100);
  const std::vector<int> four = quadtree_spread(corners, area, 4);
  ASSERT_EQ(four.size(), 4u);
  // One per quarter: the cluster's strongest (index 99) and the three lone ones.
  EXPECT_EQ(four, (std::vector<int>{99, 100, 101, 102}));
  // Asking for more keeps every lone corner and fills the rest from the cluster, at most
  // the count, each once.
  const std::vector<int> twenty = quadtree_spread(corners, area, 20);
  EXPECT_GE(twenty.size(), 17u);
  EXPECT_LE(twenty.size(), 20u);
  for (int lone : {100, 101, 102})
    EXPECT_NE(std::find(twenty.begin(), twenty.end(), lone), twenty.end());
  EXPECT_TRUE(std::is_sorted(twenty.begin(), twenty.end()));
  EXPECT_EQ(std::adjacent_find(twenty.begin(), twenty.end()), twenty.end());
  // Everything when fewer than asked; nothing outside the area.
  EXPECT_EQ(quadtree_spread(corners, area, 1000).size(), corners.size());
  EXPECT_TRUE(quadtree_spread(corners, cv::Rect(200, 200, 10, 10), 5).empty());
}

TEST(FacePyramid, LevelPixelsSampleTheFaceWhereTheLayoutSays) {
  // A linear ramp survives bilinear resizing: each level pixel must hold the ramp's value at
  // the face-image position the layout maps it to.
  const int size = 448;
  cv::Mat ramp(size, size, CV_8UC1);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x)
      ramp.at<uint8_t>(y, x) = static_cast<uint8_t>(std::lround(0.35 * x + 0.2 * y));
  cv::Mat valid(size, size, CV_8UC1, cv::Scalar(255));
  cv::circle(valid, cv::Point(0, 0), 150, cv::Scalar(0), cv::FILLED);  // an invalid corner
  cv::Mat distance;
  cv::distanceTransform(valid, distance, cv::DIST_L2, 3);
  const cv::Rect own(kMargin, kMargin, 400, 400);
  const FacePyramidLayout layout = face_pyramid_layout(distance, own, 8, 1.2, 16.0, 32, 22);
  std::vector<cv::Mat> levels;
  build_face_pyramid(ramp, layout, levels);
  ASSERT_EQ(levels.size(), 8u);
  for (size_t l = 0; l < levels.size(); ++l) {
    const PyramidLevelLayout& level = layout.levels[l];
    ASSERT_FALSE(levels[l].empty()) << "level " << l;
    EXPECT_EQ(levels[l].size(), level.size);
    EXPECT_NEAR(level.scale, std::pow(1.2, l), 1e-12);
    int checked = 0;
    for (int y = level.keypoint_area.y; y < level.keypoint_area.br().y; y += 7) {
      for (int x = level.keypoint_area.x; x < level.keypoint_area.br().x; x += 7) {
        if (!level.keypoint_mask.at<uint8_t>(y, x)) continue;
        const Eigen::Vector2d p = level.to_face_image(x, y);
        // Keypoints only in the own region, clear of the invalid corner by the patch.
        EXPECT_TRUE(own.contains(cv::Point(static_cast<int>(p.x()), static_cast<int>(p.y()))));
        EXPECT_GE(p.norm(), 150.0 + 16.0 * level.scale - 2.0);
        EXPECT_NEAR(levels[l].at<uint8_t>(y, x), 0.35 * p.x() + 0.2 * p.y(), 1.6)
            << "level " << l << " pixel " << x << "," << y;
        ++checked;
      }
    }
    EXPECT_GT(checked, 20) << "level " << l;
    // No larger than the scaled face, or than the own region with the patches' reach where
    // the margin is narrower than that reach.
    EXPECT_LE(level.size.width,
              std::max(std::ceil(size / level.scale), std::ceil(400 / level.scale) + 2 * 22) + 3);
  }
}

}  // namespace
}  // namespace cubemap_slam
