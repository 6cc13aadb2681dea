#include "cubemap_slam/synth/fisheye_renderer.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace cubemap_slam::synth {

void RenderOptions::validate() const {
  if (supersampling < 1 || supersampling > 8)
    throw std::invalid_argument("supersampling must lie in [1, 8]");
  if (vignetting < 0.0 || vignetting >= 1.0)
    throw std::invalid_argument("vignetting must lie in [0, 1)");
  if (noise_sigma < 0.0) throw std::invalid_argument("noise sigma must not be negative");
  if (motion_blur_samples < 1) throw std::invalid_argument("motion blur samples must be >= 1");
  if (exposure_s < 0.0) throw std::invalid_argument("exposure time must not be negative");
  if (rolling_shutter_s < 0.0)
    throw std::invalid_argument("rolling shutter readout time must not be negative");
}

FisheyeRenderer::FisheyeRenderer(const cubemap::CameraModel& camera, const RenderOptions& options)
    : camera_(camera), options_(options) {
  options_.validate();
  const int n = options_.supersampling;
  samples_per_pixel_ = n * n;
  const Eigen::Vector2i size = cubemap::image_size(camera);
  const int width = size.x(), height = size.y();
  const double max_angle = cubemap::field_of_view_half_angle(camera);
  const size_t pixels = static_cast<size_t>(width) * height;
  rays_.assign(pixels * samples_per_pixel_, Eigen::Vector3f::Zero());
  angular_size_.assign(pixels, 0.0f);
  vignette_.assign(pixels, 0.0f);
  cv::parallel_for_(cv::Range(0, height), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      for (int u = 0; u < width; ++u) {
        const size_t p = static_cast<size_t>(v) * width + u;
        Eigen::Vector3d centre;
        if (!cubemap::unproject(camera, Eigen::Vector2d(u, v), &centre) ||
            !cubemap::in_field_of_view(camera, centre))
          continue;
        const double angle = std::acos(std::clamp(centre.z(), -1.0, 1.0)) / max_angle;
        vignette_[p] = static_cast<float>(1.0 - options_.vignetting * angle * angle);
        Eigen::Vector3d right;
        if (!cubemap::unproject(camera, Eigen::Vector2d(u + 1.0, v), &right) &&
            !cubemap::unproject(camera, Eigen::Vector2d(u - 1.0, v), &right))
          right = centre;
        angular_size_[p] =
            static_cast<float>(std::acos(std::clamp(centre.dot(right), -1.0, 1.0)) / n);
        for (int sy = 0; sy < n; ++sy) {
          for (int sx = 0; sx < n; ++sx) {
            const Eigen::Vector2d sub(u - 0.5 + (sx + 0.5) / n, v - 0.5 + (sy + 0.5) / n);
            Eigen::Vector3d ray;
            // A sub-pixel beyond the edge of the model's image circle takes the pixel's ray.
            if (!cubemap::unproject(camera, sub, &ray)) ray = centre;
            rays_[p * samples_per_pixel_ + sy * n + sx] = ray.cast<float>();
          }
        }
      }
    }
  });
}

cv::Mat FisheyeRenderer::render(const Scene& scene,
                                const std::function<cubemap::Rigid3d(double)>& world_from_cam,
                                double time, float exposure_gain, uint64_t noise_seed) const {
  const int blur = options_.motion_blur_samples;
  const Eigen::Vector2i size = cubemap::image_size(camera_);
  const int width = size.x(), height = size.y();
  // The blur samples' poses and snapshots at one instant (a row's, or the frame's).
  struct Exposure {
    std::vector<Scene::Snapshot> snapshots;
    std::vector<Eigen::Matrix3f> rotations;
  };
  const auto blur_time = [&](double at, int b) {
    return blur == 1 ? at : at + options_.exposure_s * ((b + 0.5) / blur - 0.5);
  };
  const auto expose = [&](double at, bool whole_frame) {
    Exposure e;
    for (int b = 0; b < blur; ++b) {
      const double t = blur_time(at, b);
      const cubemap::Rigid3d pose = world_from_cam(t);
      e.rotations.push_back(pose.rotation_matrix().cast<float>());
      e.snapshots.push_back(scene.snapshot(t, pose.translation, whole_frame));
    }
    return e;
  };
  const bool rolling = options_.rolling_shutter_s > 0.0 && height > 1;
  const auto row_time = [&](int v) {
    return time + options_.rolling_shutter_s * (v / (height - 1.0) - 0.5);
  };
  const Exposure global = rolling ? Exposure{} : expose(time, true);
  // A rolling shutter's rows in blocks: each row turns by its own pose, and sees the scene
  // through an accelerated snapshot of the block's middle row moved to its own viewpoint
  // (the same hits as its own snapshot). Moving quads need each row's own time, so with
  // those every row takes a plain snapshot of its own.
  const int block_rows = rolling && scene.motions.empty() ? 16 : 1;
  const int blocks = (height + block_rows - 1) / block_rows;
  cv::Mat frame(height, width, CV_8UC1);
  // With motion blur, ray k of a pixel takes blur sample k % blur and sub-pixel sample
  // k % samples_per_pixel_ (sampling time and pixel area together, as a distributed ray tracer
  // does) instead of every pair: max(blur, n x n) rays, not blur x n x n.
  const int rays_per_pixel = std::max(blur, samples_per_pixel_);
  const float weight = 1.0f / rays_per_pixel;
  cv::parallel_for_(cv::Range(0, blocks), [&](const cv::Range& range) {
    for (int block = range.start; block < range.end; ++block) {
      const int first_row = block * block_rows;
      const int end_row = std::min(height, first_row + block_rows);
      // The block's rows' poses, row-major by blur sample, and per blur sample a snapshot
      // from the middle row's viewpoint that reaches every row's.
      std::vector<cubemap::Rigid3d> poses;
      std::vector<Scene::Snapshot> block_snapshots;
      if (block_rows > 1) {
        for (int v = first_row; v < end_row; ++v)
          for (int b = 0; b < blur; ++b) poses.push_back(world_from_cam(blur_time(row_time(v), b)));
        const int middle = (end_row - 1 - first_row) / 2;
        for (int b = 0; b < blur; ++b) {
          const Eigen::Vector3d centre = poses[middle * blur + b].translation;
          double margin = 0.0;
          for (int r = 0; r < end_row - first_row; ++r)
            margin = std::max(margin, (poses[r * blur + b].translation - centre).norm());
          block_snapshots.push_back(scene.snapshot(blur_time(row_time(first_row + middle), b),
                                                   centre, true, margin * (1.0 + 1e-6) + 1e-9));
        }
      }
      for (int v = first_row; v < end_row; ++v) {
        Exposure row_exposure;
        if (block_rows > 1) {
          for (int b = 0; b < blur; ++b) {
            const cubemap::Rigid3d& pose = poses[(v - first_row) * blur + b];
            row_exposure.rotations.push_back(pose.rotation_matrix().cast<float>());
            row_exposure.snapshots.push_back(block_snapshots[b].seen_from(pose.translation));
          }
        } else if (rolling) {
          row_exposure = expose(row_time(v), false);
        }
        const Exposure& e = rolling ? row_exposure : global;
        std::mt19937_64 rng(noise_seed * 1000003ull + static_cast<uint64_t>(v));
        std::normal_distribution<float> noise(0.0f, static_cast<float>(options_.noise_sigma));
        uint8_t* out = frame.ptr<uint8_t>(v);
        std::vector<int> hints(blur, -1);  // neighbouring rays mostly hit the same plane
        for (int u = 0; u < width; ++u) {
          const size_t p = static_cast<size_t>(v) * width + u;
          if (vignette_[p] == 0.0f) {
            out[u] = 0;
            continue;
          }
          float sum = 0.0f;
          for (int k = 0; k < rays_per_pixel; ++k) {
            const int b = k % blur;
            const Eigen::Vector3d direction =
                (e.rotations[b] * rays_[p * samples_per_pixel_ + k % samples_per_pixel_])
                    .cast<double>();
            RayHit hit;
            sum += e.snapshots[b].cast(direction, angular_size_[p], &hints[b], &hit)
                       ? hit.intensity
                       : scene.sky_intensity;
          }
          const float value = sum * weight * vignette_[p] * exposure_gain +
                              (options_.noise_sigma > 0.0 ? noise(rng) : 0.0f);
          out[u] = cv::saturate_cast<uint8_t>(value);
        }
      }
    }
  });
  return frame;
}

cv::Mat covered_lens_frame(const cubemap::CameraModel& camera, double noise_sigma, uint64_t seed) {
  const Eigen::Vector2i size = cubemap::image_size(camera);
  cv::Mat frame(size.y(), size.x(), CV_8UC1, cv::Scalar(6));
  cv::Mat noise(frame.size(), CV_16SC1);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::NORMAL, 0.0, noise_sigma);
  cv::Mat sum;
  cv::add(frame, noise, sum, cv::noArray(), CV_16SC1);
  sum.convertTo(frame, CV_8UC1);
  return frame;
}

}  // namespace cubemap_slam::synth
