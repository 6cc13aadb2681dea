#include "cubemap/cubemap_remapper.h"

#include <limits>
#include <stdexcept>

namespace cubemap {

cv::Mat compute_source_positions(const CameraModel& camera, const VirtualPinhole& view,
                                 ProjectionMethod method) {
  const auto* ocam = std::get_if<OcamModel>(&camera);
  cv::Mat positions(view.height, view.width, CV_32FC2);
  constexpr float kInvalid = std::numeric_limits<float>::quiet_NaN();
  cv::parallel_for_(cv::Range(0, view.height), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      cv::Vec2f* row = positions.ptr<cv::Vec2f>(y);
      for (int x = 0; x < view.width; ++x) {
        const Eigen::Vector3d ray = view.unproject(Eigen::Vector2d(x, y));
        Eigen::Vector2d pixel;
        const bool seen = ocam != nullptr ? ocam->project<double>(ray, &pixel, method)
                                          : project(camera, ray, &pixel);
        if (seen) {
          row[x] = cv::Vec2f(static_cast<float>(pixel.x()), static_cast<float>(pixel.y()));
        } else {
          row[x] = cv::Vec2f(kInvalid, kInvalid);
        }
      }
    }
  });
  return positions;
}

cv::Mat fisheye_valid_mask(const CameraModel& camera) {
  const Eigen::Vector2i size = image_size(camera);
  cv::Mat mask(size.y(), size.x(), CV_8UC1);
  cv::parallel_for_(cv::Range(0, mask.rows), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      uint8_t* row = mask.ptr<uint8_t>(v);
      for (int u = 0; u < mask.cols; ++u) {
        row[u] = is_valid_pixel(camera, Eigen::Vector2d(u, v)) ? 255 : 0;
      }
    }
  });
  return mask;
}

CubemapRemapper::CubemapRemapper(const CameraModel& camera, int face_size, int margin)
    : CubemapRemapper(camera, CubeGeometry(face_size, margin),
                      faces_for_field_of_view(field_of_view_half_angle(camera))) {}

CubemapRemapper::CubemapRemapper(const CameraModel& camera, const CubeGeometry& geometry,
                                 std::vector<CubeFace> faces)
    : geometry_(geometry),
      faces_(std::move(faces)),
      camera_size_(image_size(camera).x(), image_size(camera).y()) {
  // One lookup for all faces, stacked vertically: a frame is prepared once for all of them.
  slot_.fill(-1);
  std::vector<cv::Mat> maps;
  for (CubeFace face : faces_) {
    if (slot_[index_of(face)] >= 0) throw std::invalid_argument("a cube face is listed twice");
    slot_[index_of(face)] = static_cast<int>(maps.size());
    maps.push_back(compute_source_positions(camera, geometry_.padded_face_view(face)));
  }
  if (maps.empty()) throw std::invalid_argument("a cubemap remapper needs at least one face");
  cv::Mat stacked;
  cv::vconcat(maps, stacked);
  warp_ = PixelWarp::from_map(stacked, camera_size_);
}

cv::Mat CubemapRemapper::mask(CubeFace face) const {
  const int slot = slot_[index_of(face)];
  if (slot < 0) return cv::Mat();
  const int side = geometry_.padded_size();
  return warp_.mask().rowRange(slot * side, (slot + 1) * side);
}

std::optional<Eigen::Vector2d> CubemapRemapper::sampled_position(CubeFace face, int x,
                                                                 int y) const {
  const int slot = slot_[index_of(face)];
  const int side = geometry_.padded_size();
  if (slot < 0 || y < 0 || y >= side) return std::nullopt;
  return warp_.sampled_position(x, slot * side + y);
}

void CubemapRemapper::remap(const cv::Mat& fisheye, CubemapImages& out) const {
  warp_.apply(fisheye, out.stacked);
  const int side = geometry_.padded_size();
  for (CubeFace face : kAllCubeFaces) {
    const int slot = slot_[index_of(face)];
    if (slot >= 0) {
      out.faces[index_of(face)] = out.stacked.rowRange(slot * side, (slot + 1) * side);
    } else {
      out.faces[index_of(face)].release();
    }
  }
}

cv::Point CubemapRemapper::cross_origin(CubeFace face, int w) {
  switch (face) {
    case CubeFace::kTop:
      return {w, 0};
    case CubeFace::kLeft:
      return {0, w};
    case CubeFace::kFront:
      return {w, w};
    case CubeFace::kRight:
      return {2 * w, w};
    case CubeFace::kBack:
      return {3 * w, w};
    case CubeFace::kBottom:
      return {w, 2 * w};
  }
  return {0, 0};
}

namespace {

void place_faces(const std::array<cv::Mat, kNumCubeFaces>& faces, const CubeGeometry& geometry,
                 int type, cv::Mat& cross) {
  const int w = geometry.face_size();
  const int m = geometry.margin();
  cross.create(3 * w, 4 * w, type);
  cross.setTo(0);
  for (CubeFace face : kAllCubeFaces) {
    const cv::Mat& image = faces[index_of(face)];
    if (image.empty()) continue;
    if (image.type() != type) throw std::invalid_argument("cube faces of mixed image types");
    image(cv::Rect(m, m, w, w))
        .copyTo(cross(cv::Rect(CubemapRemapper::cross_origin(face, w), cv::Size(w, w))));
  }
}

}  // namespace

void CubemapRemapper::compose_cross(const CubemapImages& images, cv::Mat& cross) const {
  int type = -1;
  for (const cv::Mat& image : images.faces) {
    if (!image.empty()) type = image.type();
  }
  if (type < 0) throw std::invalid_argument("no cube faces to compose");
  place_faces(images.faces, geometry_, type, cross);
}

void CubemapRemapper::remap_cross(const cv::Mat& fisheye, cv::Mat& cross) const {
  CubemapImages images;
  remap(fisheye, images);
  compose_cross(images, cross);
}

cv::Mat CubemapRemapper::cross_mask() const {
  std::array<cv::Mat, kNumCubeFaces> masks;
  for (CubeFace face : faces_) masks[index_of(face)] = mask(face);
  cv::Mat cross;
  place_faces(masks, geometry_, CV_8UC1, cross);
  return cross;
}

PinholeRectifier::PinholeRectifier(const CameraModel& camera, const VirtualPinhole& view)
    : view_(view),
      warp_(PixelWarp::from_map(compute_source_positions(camera, view),
                                cv::Size(image_size(camera).x(), image_size(camera).y()))) {}

}  // namespace cubemap
