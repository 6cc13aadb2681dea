// Remap time per fisheye frame to five 650 x 650 cube faces: our fixed-point run-length LUT
// against OpenCV's cv::remap used as fast as it goes: fixed-point maps (cv::convertMaps),
// every sample inside the frame and the pixels outside the lens masked after (and the same
// with float maps). One thread.
//   build/benchmarks/remap_benchmark
#include <benchmark/benchmark.h>

#include <opencv2/imgproc.hpp>

#include "cubemap/builtin_cameras.h"
#include "cubemap/cubemap_remapper.h"

namespace {

using cubemap::CubeFace;
using cubemap::OcamModel;

constexpr int kFaceSize = 650;

// A 1280 x 720, 190-degree camera: Lafida cam0 scaled to 1280 px wide, cropped to 720 rows.
OcamModel camera_1280x720() {
  const OcamModel scaled = cubemap::lafida_cam0_camera().scaled(1280.0 / 754.0, 1280, 815);
  cubemap::OcamParams params = scaled.params();
  params.height = 720;
  params.center.y() -= 0.5 * (815 - 720);
  return OcamModel(params);
}

const OcamModel& camera(int which) {
  static const OcamModel small = cubemap::lafida_cam0_camera();
  static const OcamModel large = camera_1280x720();
  return which == 0 ? small : large;
}

cv::Mat test_frame(const OcamModel& cam, int type) {
  cv::Mat frame(cam.height(), cam.width(), type);
  cv::randu(frame, 0, 255);
  cv::GaussianBlur(frame, frame, cv::Size(5, 5), 1.5);
  return frame;
}

struct FloatMaps {
  std::vector<cv::Mat> x, y;
  std::vector<cv::Mat> outside;  ///< per face, 255 where no sample of the frame is seen
};

// A face pixel is outside when its ray misses the lens (NaN) or lands off the frame. Its
// sample points at the frame's centre, which keeps every sample on OpenCV's fast path (a
// sample off the frame takes its border path, ~3x slower); the outside is masked after.
FloatMaps float_maps(const OcamModel& cam) {
  const cubemap::CubeGeometry cube(kFaceSize);
  const float w = static_cast<float>(cam.width()), h = static_cast<float>(cam.height());
  FloatMaps maps;
  for (CubeFace face : cubemap::faces_for_field_of_view(cam.max_angle())) {
    cv::Mat positions = cubemap::compute_source_positions(cam, cube.padded_face_view(face));
    cv::Mat outside(positions.size(), CV_8UC1, cv::Scalar(0));
    for (int r = 0; r < positions.rows; ++r) {
      for (int c = 0; c < positions.cols; ++c) {
        cv::Vec2f& p = positions.at<cv::Vec2f>(r, c);
        if (p[0] >= 0.0f && p[0] <= w - 1.0f && p[1] >= 0.0f && p[1] <= h - 1.0f) continue;
        outside.at<uint8_t>(r, c) = 255;  // (NaN fails every comparison)
        p = cv::Vec2f(0.5f * w, 0.5f * h);
      }
    }
    std::vector<cv::Mat> xy;
    cv::split(positions, xy);
    maps.x.push_back(xy[0]);
    maps.y.push_back(xy[1]);
    maps.outside.push_back(outside);
  }
  return maps;
}

void set_labels(benchmark::State& state, const OcamModel& cam, int channels) {
  state.SetLabel(std::to_string(cam.width()) + "x" + std::to_string(cam.height()) + " -> 5x" +
                 std::to_string(kFaceSize) + "^2, " + (channels == 1 ? "gray" : "colour"));
  state.SetItemsProcessed(state.iterations());
}

void BM_CubemapRemapper(benchmark::State& state) {
  cv::setNumThreads(1);
  const OcamModel& cam = camera(static_cast<int>(state.range(0)));
  const int type = state.range(1) == 1 ? CV_8UC1 : CV_8UC3;
  const cubemap::CubemapRemapper remapper(cam, kFaceSize);
  const cv::Mat frame = test_frame(cam, type);
  cubemap::CubemapImages faces;
  for (auto _ : state) {
    remapper.remap(frame, faces);
    benchmark::DoNotOptimize(faces.faces[0].data);
  }
  state.counters["valid_px"] = static_cast<double>(remapper.warp().valid_pixel_count());
  set_labels(state, cam, static_cast<int>(state.range(1)));
}

void BM_OpenCvRemapFloatMaps(benchmark::State& state) {
  cv::setNumThreads(1);
  const OcamModel& cam = camera(static_cast<int>(state.range(0)));
  const int type = state.range(1) == 1 ? CV_8UC1 : CV_8UC3;
  const FloatMaps maps = float_maps(cam);
  const cv::Mat frame = test_frame(cam, type);
  std::vector<cv::Mat> faces(maps.x.size());
  for (auto _ : state) {
    for (size_t i = 0; i < maps.x.size(); ++i) {
      cv::remap(frame, faces[i], maps.x[i], maps.y[i], cv::INTER_LINEAR, cv::BORDER_CONSTANT);
      faces[i].setTo(0, maps.outside[i]);
    }
    benchmark::DoNotOptimize(faces[0].data);
  }
  set_labels(state, cam, static_cast<int>(state.range(1)));
}

// The fastest fair use of OpenCV: fixed-point maps, every sample inside the frame, then the
// outside set to 0 as ours writes it.
void BM_OpenCvRemapFixedPointMaps(benchmark::State& state) {
  cv::setNumThreads(1);
  const OcamModel& cam = camera(static_cast<int>(state.range(0)));
  const int type = state.range(1) == 1 ? CV_8UC1 : CV_8UC3;
  const FloatMaps maps = float_maps(cam);
  std::vector<cv::Mat> map1(maps.x.size()), map2(maps.x.size());
  for (size_t i = 0; i < maps.x.size(); ++i) {
    cv::convertMaps(maps.x[i], maps.y[i], map1[i], map2[i], CV_16SC2);
  }
  const cv::Mat frame = test_frame(cam, type);
  std::vector<cv::Mat> faces(maps.x.size());
  for (auto _ : state) {
    for (size_t i = 0; i < maps.x.size(); ++i) {
      cv::remap(frame, faces[i], map1[i], map2[i], cv::INTER_LINEAR, cv::BORDER_CONSTANT);
      faces[i].setTo(0, maps.outside[i]);
    }
    benchmark::DoNotOptimize(faces[0].data);
  }
  set_labels(state, cam, static_cast<int>(state.range(1)));
}

// Args: {camera: 0 = 754x480, 1 = 1280x720; channels}.
#define CUBEMAP_REMAP_ARGS \
  ->Args({0, 1})->Args({1, 1})->Args({0, 3})->Args({1, 3})->Unit(benchmark::kMillisecond)
BENCHMARK(BM_CubemapRemapper) CUBEMAP_REMAP_ARGS;
BENCHMARK(BM_OpenCvRemapFloatMaps) CUBEMAP_REMAP_ARGS;
BENCHMARK(BM_OpenCvRemapFixedPointMaps) CUBEMAP_REMAP_ARGS;

}  // namespace

BENCHMARK_MAIN();
