#include "cubemap_slam/synth/texture.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <random>

namespace cubemap_slam::synth {
namespace fs = std::filesystem;

namespace {
constexpr int kMaxTextureSide = 1024;
constexpr int kFastThreshold = 20;
constexpr double kMinCornersPerMegapixel = 2000.0;

// Enough corners for ORB: soft close-ups (bokeh) and flat artwork make featureless walls.
bool has_corners(const cv::Mat& gray) {
  static const cv::Ptr<cv::FastFeatureDetector> fast =
      cv::FastFeatureDetector::create(kFastThreshold);
  std::vector<cv::KeyPoint> corners;
  fast->detect(gray, corners);
  return corners.size() * 1e6 / gray.total() >= kMinCornersPerMegapixel;
}

bool is_picture(const fs::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
}
}  // namespace

Texture::Texture(const cv::Mat& gray) {
  cv::Mat level;
  gray.convertTo(level, CV_32F);
  levels_.push_back(level);
  while (levels_.back().cols > 4 && levels_.back().rows > 4) {
    cv::Mat next;
    cv::pyrDown(levels_.back(), next);
    levels_.push_back(next);
  }
}

float Texture::bilinear(int level, double u, double v) const {
  const cv::Mat& image = levels_[level];
  const double scale = std::ldexp(1.0, -level);
  const double x = u * scale - 0.5, y = v * scale - 0.5;
  const double fx = std::floor(x), fy = std::floor(y);
  const float ax = static_cast<float>(x - fx), ay = static_cast<float>(y - fy);
  auto wrap = [](long i, int n) { return static_cast<int>(((i % n) + n) % n); };
  const int x0 = wrap(static_cast<long>(fx), image.cols),
            x1 = wrap(static_cast<long>(fx) + 1, image.cols);
  const int y0 = wrap(static_cast<long>(fy), image.rows),
            y1 = wrap(static_cast<long>(fy) + 1, image.rows);
  const float* r0 = image.ptr<float>(y0);
  const float* r1 = image.ptr<float>(y1);
  const float top = r0[x0] + ax * (r0[x1] - r0[x0]);
  const float bottom = r1[x0] + ax * (r1[x1] - r1[x0]);
  return top + ay * (bottom - top);
}

float Texture::sample(double u, double v, double footprint) const {
  const double lod = std::log2(std::max(footprint, 1.0));
  const int max_level = static_cast<int>(levels_.size()) - 1;
  const int l0 = std::min(static_cast<int>(lod), max_level);
  const int l1 = std::min(l0 + 1, max_level);
  const float t = static_cast<float>(std::min(lod - l0, 1.0));
  const float a = bilinear(l0, u, v);
  return l1 == l0 ? a : a + t * (bilinear(l1, u, v) - a);
}

std::vector<std::string> photograph_folders() { return {"/usr/share/backgrounds/mate/nature"}; }

std::vector<std::string> texture_pool_folders() {
  return {"/usr/share/backgrounds", "/usr/share/desktop-base"};
}

std::vector<std::string> texture_pool_files() {
  std::vector<std::string> files;
  for (const std::string& folder : texture_pool_folders()) {
    std::error_code error;
    if (!fs::is_directory(folder, error)) continue;
    for (auto it = fs::recursive_directory_iterator(
             folder, fs::directory_options::skip_permission_denied, error);
         !error && it != fs::recursive_directory_iterator(); it.increment(error)) {
      if (it->is_regular_file(error) && is_picture(it->path()))
        files.push_back(it->path().string());
    }
  }
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  return files;
}

std::vector<Texture> random_scene_textures(const std::vector<std::string>& files, int count,
                                           std::mt19937& rng, int procedural_side) {
  std::vector<Texture> textures;
  std::vector<size_t> order(files.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const cv::Ptr<cv::CLAHE> clahe = cv::createCLAHE(3.0, cv::Size(8, 8));
  // Each photograph gives up to three crops; one pass over the shuffled files at most.
  for (size_t k = 0; k < order.size() && static_cast<int>(textures.size()) < count; ++k) {
    cv::Mat photo = cv::imread(files[order[k]], cv::IMREAD_GRAYSCALE);
    if (photo.empty() || std::min(photo.cols, photo.rows) < 256) continue;
    const int crops = 1 + static_cast<int>(unit(rng) * 3.0);
    for (int c = 0; c < crops && static_cast<int>(textures.size()) < count; ++c) {
      const double share = 0.5 + 0.5 * unit(rng);  // side: half to all, a quarter of the area up
      const int w = std::max(128, static_cast<int>(photo.cols * share));
      const int h = std::max(128, static_cast<int>(photo.rows * share));
      const int x = static_cast<int>(unit(rng) * (photo.cols - w));
      const int y = static_cast<int>(unit(rng) * (photo.rows - h));
      cv::Mat gray = photo(cv::Rect(x, y, w, h)).clone();
      const double scale = static_cast<double>(kMaxTextureSide) / std::max(gray.cols, gray.rows);
      if (scale < 1.0) cv::resize(gray, gray, cv::Size(), scale, scale, cv::INTER_AREA);
      const int turns = static_cast<int>(unit(rng) * 4.0);
      if (turns > 0) cv::rotate(gray, gray, turns - 1);  // 90 cw, 180, 90 ccw
      if (unit(rng) < 0.5) cv::flip(gray, gray, 1);
      clahe->apply(gray, gray);
      const double contrast = 0.6 + 0.6 * unit(rng), brightness = -30.0 + 60.0 * unit(rng);
      gray.convertTo(gray, CV_8U, contrast, 128.0 * (1.0 - contrast) + brightness);
      if (!has_corners(gray)) break;  // this photograph is too soft: the next one
      textures.emplace_back(gray);
    }
  }
  for (int i = 0; static_cast<int>(textures.size()) < count; ++i)
    textures.emplace_back(procedural_texture(procedural_side, static_cast<unsigned>(rng())));
  return textures;
}

cv::Mat procedural_texture(int size, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  cv::Mat texture(size, size, CV_32F, cv::Scalar(0));
  // Noise octaves: coarse to fine.
  for (int cells = 4; cells <= size / 4; cells *= 2) {
    cv::Mat coarse(cells, cells, CV_32F);
    for (int y = 0; y < cells; ++y) {
      for (int x = 0; x < cells; ++x) coarse.at<float>(y, x) = static_cast<float>(unit(rng) - 0.5);
    }
    cv::Mat fine;
    cv::resize(coarse, fine, cv::Size(size, size), 0, 0, cv::INTER_CUBIC);
    texture += fine * (40.0 * std::pow(cells / 4.0, -0.2));
  }
  texture += 128.0;
  // Shapes with sharp corners at many sizes: corners for every pyramid level. One draw per
  // statement, so that every compiler makes the same texture (the order is the one GCC gave
  // the draws that were once arguments of one call: the last argument first).
  for (int i = 0; i < size; ++i) {
    const double extent = size * (0.004 + 0.07 * std::pow(unit(rng), 3.0));
    const double cy = unit(rng) * size;
    const double cx = unit(rng) * size;
    const cv::Point2f c(static_cast<float>(cx), static_cast<float>(cy));
    const cv::Scalar value(30 + 200 * unit(rng));
    if (unit(rng) < 0.5) {
      const double angle_degrees = unit(rng) * 180;
      const double aspect = 0.4 + unit(rng);
      const cv::RotatedRect box(
          c, cv::Size2f(static_cast<float>(extent), static_cast<float>(extent * aspect)),
          static_cast<float>(angle_degrees));
      cv::Point2f corners[4];
      box.points(corners);
      std::vector<cv::Point> polygon(corners, corners + 4);
      cv::fillConvexPoly(texture, polygon, value, cv::LINE_AA);
    } else {
      cv::circle(texture, c, static_cast<int>(extent / 2), value, -1, cv::LINE_AA);
    }
  }
  cv::Mat clipped;
  cv::min(cv::max(texture, 0.0), 255.0, clipped);
  return clipped;
}

std::vector<Texture> load_scene_textures(int count, unsigned seed, bool use_photographs) {
  std::vector<Texture> textures;
  if (use_photographs) {
    std::vector<fs::path> files;
    for (const std::string& folder : photograph_folders()) {
      std::error_code error;
      if (!fs::is_directory(folder, error)) continue;
      for (const auto& entry : fs::directory_iterator(folder)) {
        const std::string ext = entry.path().extension().string();
        if (ext == ".jpg" || ext == ".png") files.push_back(entry.path());
      }
    }
    std::sort(files.begin(), files.end());
    const cv::Ptr<cv::CLAHE> clahe = cv::createCLAHE(3.0, cv::Size(8, 8));
    for (const fs::path& file : files) {
      cv::Mat gray = cv::imread(file.string(), cv::IMREAD_GRAYSCALE);
      if (gray.empty()) continue;
      const double scale = static_cast<double>(kMaxTextureSide) / std::max(gray.cols, gray.rows);
      if (scale < 1.0) cv::resize(gray, gray, cv::Size(), scale, scale, cv::INTER_AREA);
      clahe->apply(gray, gray);
      if (!has_corners(gray)) continue;
      textures.emplace_back(gray);
    }
  }
  for (int i = 0; static_cast<int>(textures.size()) < count || i < 4; ++i) {
    textures.emplace_back(procedural_texture(kMaxTextureSide, seed * 7919u + i));
  }
  return textures;
}

}  // namespace cubemap_slam::synth
