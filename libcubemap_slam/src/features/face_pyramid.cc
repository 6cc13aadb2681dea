#include "cubemap_slam/features/face_pyramid.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace cubemap_slam {
namespace {

// Whether a keypoint of a level with `scale` may lie at face-image pixel (fx, fy).
bool keypoint_valid(const cv::Mat& distance, const cv::Rect& own, double scale, double patch_radius,
                    double fx, double fy) {
  if (fx < own.x || fy < own.y || fx >= own.x + own.width || fy >= own.y + own.height) return false;
  const int ix = std::clamp(static_cast<int>(std::lround(fx)), 0, distance.cols - 1);
  const int iy = std::clamp(static_cast<int>(std::lround(fy)), 0, distance.rows - 1);
  return distance.at<float>(iy, ix) >= patch_radius * scale;
}

// Keypoint-valid pixels of a level in level coordinates, over the whole scaled face.
cv::Mat level_validity(const cv::Mat& distance, const cv::Rect& own, double scale,
                       double patch_radius, cv::Size level_size) {
  cv::Mat valid = cv::Mat::zeros(level_size, CV_8UC1);
  for (int y = 0; y < level_size.height; ++y)
    for (int x = 0; x < level_size.width; ++x)
      if (keypoint_valid(distance, own, scale, patch_radius, (x + 0.5) * scale - 0.5,
                         (y + 0.5) * scale - 0.5))
        valid.at<uint8_t>(y, x) = 255;
  return valid;
}

cv::Rect bounding_box(const cv::Mat& mask) {
  std::vector<cv::Point> points;
  cv::findNonZero(mask, points);
  return points.empty() ? cv::Rect() : cv::boundingRect(points);
}

}  // namespace

FacePyramidLayout face_pyramid_layout(const cv::Mat& distance_to_invalid,
                                      const cv::Rect& own_region, int num_levels,
                                      double scale_factor, double patch_radius, int cell_size,
                                      int reach) {
  if (distance_to_invalid.type() != CV_32FC1 || num_levels < 1 || scale_factor <= 1.0 ||
      cell_size < 4 || reach < 0) {
    throw std::invalid_argument("face_pyramid_layout: invalid arguments");
  }
  const cv::Size face_size = distance_to_invalid.size();
  // Per level, in level coordinates: the keypoint-valid pixels and the window they need.
  std::vector<cv::Mat> validity(num_levels);
  std::vector<cv::Rect> wanted(num_levels);
  for (int l = 0; l < num_levels; ++l) {
    const double scale = std::pow(scale_factor, l);
    const cv::Size size(static_cast<int>(std::ceil(face_size.width / scale)),
                        static_cast<int>(std::ceil(face_size.height / scale)));
    validity[l] = level_validity(distance_to_invalid, own_region, scale, patch_radius, size);
    const cv::Rect box = bounding_box(validity[l]);
    wanted[l] = box.area() > 0 ? cv::Rect(box.x - reach, box.y - reach, box.width + 2 * reach,
                                          box.height + 2 * reach)
                               : cv::Rect();
  }
  // Each level is resized from the one before: within the scaled face, a level's window grows
  // to hold what the next level needs there (bilinear reads one pixel either side); past the
  // scaled face a level reflects its own border, as OpenCV's ORB does.
  std::vector<cv::Rect> extent(num_levels);
  for (int l = 0; l < num_levels; ++l) {
    const double scale = std::pow(scale_factor, l);
    extent[l] = cv::Rect(0, 0, static_cast<int>(std::ceil(face_size.width / scale)),
                         static_cast<int>(std::ceil(face_size.height / scale)));
  }
  // Pixels of the level below (whose coordinates start at `origin`) that resizing needs to
  // produce the level-coordinate window `target`.
  auto source_of = [scale_factor](const cv::Rect& target, double origin_x, double origin_y) {
    const int x0 =
        static_cast<int>(std::floor((target.x + 0.5) * scale_factor - 0.5 - origin_x)) - 1;
    const int y0 =
        static_cast<int>(std::floor((target.y + 0.5) * scale_factor - 0.5 - origin_y)) - 1;
    const int x1 =
        static_cast<int>(std::ceil((target.br().x + 0.5) * scale_factor - 0.5 - origin_x)) + 1;
    const int y1 =
        static_cast<int>(std::ceil((target.br().y + 0.5) * scale_factor - 0.5 - origin_y)) + 1;
    return cv::Rect(x0, y0, x1 - x0, y1 - y0);
  };
  for (int l = num_levels - 1; l >= 1; --l) {
    const cv::Rect inside = wanted[l] & extent[l];
    if (inside.area() <= 0) continue;
    const cv::Rect need = source_of(inside, 0.0, 0.0) & extent[l - 1];
    wanted[l - 1] = wanted[l - 1].area() > 0 ? (wanted[l - 1] | need) : need;
  }
  FacePyramidLayout layout;
  layout.scale_factor = scale_factor;
  layout.levels.resize(num_levels);
  double origin_x = 0.0, origin_y = 0.0;  // level coordinates of the previous image's (0, 0)
  cv::Size previous = face_size;
  for (int l = 0; l < num_levels; ++l) {
    PyramidLevelLayout& level = layout.levels[l];
    level.scale = std::pow(scale_factor, l);
    const cv::Rect target = wanted[l] & extent[l];
    if (target.area() <= 0 || previous.area() <= 0) {
      previous = cv::Size();
      continue;
    }
    // The resized part: from a window of the previous image, clipped to it.
    const cv::Rect source =
        (l == 0 ? target : source_of(target, origin_x, origin_y)) & cv::Rect(cv::Point(), previous);
    if (source.area() <= 0) {
      previous = cv::Size();
      continue;
    }
    level.source = source;
    double resized_x, resized_y;
    cv::Size resized;
    if (l == 0) {
      resized_x = source.x;
      resized_y = source.y;
      resized = source.size();
    } else {
      resized_x = (origin_x + source.x) / scale_factor;
      resized_y = (origin_y + source.y) / scale_factor;
      // cv::resize with factors 1 / scale_factor and no size gives round(width / factor).
      resized = cv::Size(cvRound(source.width * (1.0 / scale_factor)),
                         cvRound(source.height * (1.0 / scale_factor)));
    }
    // The reflected border around it, out to the window the level's keypoints need.
    const int left = std::max(0, static_cast<int>(std::ceil(resized_x - wanted[l].x)));
    const int top = std::max(0, static_cast<int>(std::ceil(resized_y - wanted[l].y)));
    const int right =
        std::max(0, static_cast<int>(std::ceil(wanted[l].br().x - (resized_x + resized.width))));
    const int bottom =
        std::max(0, static_cast<int>(std::ceil(wanted[l].br().y - (resized_y + resized.height))));
    level.resized = cv::Rect(left, top, resized.width, resized.height);
    level.size = cv::Size(resized.width + left + right, resized.height + top + bottom);
    origin_x = resized_x - left;
    origin_y = resized_y - top;
    level.origin = Eigen::Vector2d(origin_x, origin_y);
    previous = level.size;
    // Keypoints where the level coordinates are valid and the patch stays inside the image.
    level.keypoint_mask = cv::Mat::zeros(level.size, CV_8UC1);
    for (int y = reach; y < level.size.height - reach; ++y) {
      for (int x = reach; x < level.size.width - reach; ++x) {
        const Eigen::Vector2d face_pixel = level.to_face_image(x, y);
        if (keypoint_valid(distance_to_invalid, own_region, level.scale, patch_radius,
                           face_pixel.x(), face_pixel.y()))
          level.keypoint_mask.at<uint8_t>(y, x) = 255;
      }
    }
    level.keypoint_area = bounding_box(level.keypoint_mask);
    const cv::Rect& area = level.keypoint_area;
    for (int y = area.y; y < area.br().y; y += cell_size) {
      for (int x = area.x; x < area.br().x; x += cell_size) {
        const cv::Rect cell = cv::Rect(x, y, cell_size, cell_size) & area;
        if (cv::countNonZero(level.keypoint_mask(cell)) > 0) level.cells.push_back(cell);
      }
    }
  }
  return layout;
}

void build_face_pyramid(const cv::Mat& face_image, const FacePyramidLayout& layout,
                        std::vector<cv::Mat>& levels) {
  levels.resize(layout.levels.size());
  cv::Mat resized;
  for (size_t l = 0; l < layout.levels.size(); ++l) {
    const PyramidLevelLayout& level = layout.levels[l];
    if (level.size.area() <= 0) {
      levels[l] = cv::Mat();
      continue;
    }
    const bool bordered = level.resized.size() != level.size;
    cv::Mat& target = bordered ? resized : levels[l];
    if (l == 0) {
      target = face_image(level.source);
    } else {
      const double factor = 1.0 / layout.scale_factor;
      cv::resize(levels[l - 1](level.source), target, cv::Size(), factor, factor, cv::INTER_LINEAR);
    }
    if (target.size() != level.resized.size())
      throw std::logic_error("build_face_pyramid: a level's size differs from its layout");
    if (bordered) {
      cv::copyMakeBorder(target, levels[l], level.resized.y,
                         level.size.height - level.resized.br().y, level.resized.x,
                         level.size.width - level.resized.br().x, cv::BORDER_REFLECT_101);
    }
  }
}

}  // namespace cubemap_slam
