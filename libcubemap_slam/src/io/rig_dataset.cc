#include "cubemap_slam/io/rig_dataset.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>

#include "cubemap/camera_models/camera_file.h"
#include "cubemap/camera_models/camera_rig_file.h"
#include "cubemap/file_format_error.h"
#include "cubemap_slam/io/atomic_file.h"
#include "cubemap_slam/io/text_records.h"

namespace cubemap_slam {
namespace fs = std::filesystem;

namespace {

/// The calibration files looked for in the folder, in this order.
constexpr const char* kCalibrationFiles[] = {"camchain.yaml", "dso/camchain.yaml", "rig.yaml"};

/// The comma-separated fields of a CSV line (spaces around them dropped).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields;
  std::stringstream in(line);
  std::string field;
  while (std::getline(in, field, ',')) {
    const size_t a = field.find_first_not_of(" \t\r");
    const size_t b = field.find_last_not_of(" \t\r");
    fields.push_back(a == std::string::npos ? "" : field.substr(a, b - a + 1));
  }
  return fields;
}

bool parse_nanoseconds(const std::string& text, int64_t* ns) {
  if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos) return false;
  errno = 0;
  char* end = nullptr;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (errno != 0 || *end != '\0') return false;
  *ns = value;
  return true;
}

double seconds(int64_t ns) { return static_cast<double>(ns) * 1e-9; }

struct CameraImage {
  int64_t timestamp_ns = 0;
  std::string file;
};

/// A camera's data.csv: "timestamp [ns],filename" per line.
std::vector<CameraImage> read_camera_list(const std::string& path) {
  std::vector<CameraImage> images;
  for_each_record(path, "camera's image list", [&](int line, std::istringstream& record) {
    const std::vector<std::string> fields = csv_fields(record.str());
    CameraImage image;
    if (fields.size() != 2 || !parse_nanoseconds(fields[0], &image.timestamp_ns) ||
        fields[1].empty())
      throw cubemap::FileFormatError(path, line, "expected 'timestamp [ns],filename'");
    if (!images.empty() && image.timestamp_ns <= images.back().timestamp_ns)
      throw cubemap::FileFormatError(path, line, "timestamps must increase");
    image.file = fields[1];
    images.push_back(image);
  });
  if (images.empty()) throw cubemap::FileFormatError(path, 0, "no images listed");
  return images;
}

/// EuRoC's state_groundtruth_estimate0 or TUM-VI's mocap0: timestamp [ns], p xyz, q wxyz.
Trajectory read_body_groundtruth(const std::string& path) {
  Trajectory poses;
  for_each_record(path, "ground truth", [&](int line, std::istringstream& record) {
    const std::vector<std::string> fields = csv_fields(record.str());
    int64_t ns = 0;
    double v[7];
    bool ok = fields.size() >= 8 && parse_nanoseconds(fields[0], &ns);
    for (int i = 0; ok && i < 7; ++i) ok = parse_number(fields[i + 1], &v[i]);
    if (!ok)
      throw cubemap::FileFormatError(
          path, line, "expected 'timestamp [ns], px, py, pz, qw, qx, qy, qz' (numbers)");
    const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
    if (!(q.norm() > 0.5 && q.norm() < 1.5))
      throw cubemap::FileFormatError(path, line, "the quaternion is not a rotation");
    if (!poses.empty() && seconds(ns) <= poses.back().timestamp)
      throw cubemap::FileFormatError(path, line, "timestamps must increase");
    poses.push_back({seconds(ns), cubemap::Rigid3d(q, Eigen::Vector3d(v[0], v[1], v[2]))});
  });
  if (poses.empty()) throw cubemap::FileFormatError(path, 0, "no poses");
  return poses;
}

/// The camera folders mav0/cam0, mav0/cam1, ... (consecutive from 0).
size_t count_cameras(const fs::path& mav0) {
  size_t n = 0;
  std::error_code error;
  while (fs::is_directory(mav0 / ("cam" + std::to_string(n)), error)) ++n;
  return n;
}

}  // namespace

bool RigDataset::has_layout(const std::string& folder) {
  std::error_code error;
  return fs::is_directory(fs::path(folder) / "mav0" / "cam0", error);
}

RigDataset RigDataset::open(const std::string& folder, const std::string& calib) {
  if (!fs::is_directory(folder))
    throw cubemap::FileFormatError(folder, 0, "no such dataset folder");
  const fs::path mav0 = fs::path(folder) / "mav0";
  const size_t cameras = count_cameras(mav0);
  if (cameras == 0)
    throw cubemap::FileFormatError(folder, 0, "no mav0/cam0 folder (not a EuRoC / TUM-VI layout)");
  RigDataset d;
  d.folder_ = folder;
  d.calibration_file_ = calib;
  for (const char* name : kCalibrationFiles) {
    if (!d.calibration_file_.empty()) break;
    std::error_code error;
    if (fs::exists(fs::path(folder) / name, error))
      d.calibration_file_ = (fs::path(folder) / name).string();
  }
  if (!d.calibration_file_.empty()) {
    d.rig_ = cubemap::read_camera_rig(d.calibration_file_);
  } else {
    // EuRoC: each camera's sensor.yaml, its T_BS on the body.
    d.calibration_file_ = (mav0 / "cam*" / "sensor.yaml").string();
    d.rig_.body = "imu";
    for (size_t c = 0; c < cameras; ++c) {
      const fs::path sensor = mav0 / ("cam" + std::to_string(c)) / "sensor.yaml";
      std::error_code error;
      if (!fs::exists(sensor, error))
        throw cubemap::FileFormatError(folder, 0,
                                       "no camchain.yaml, dso/camchain.yaml, rig.yaml or "
                                       "mav0/camN/sensor.yaml: give the rig's calibration with "
                                       "--calib");
      cubemap::RigCamera camera = cubemap::read_camera_rig(sensor.string()).cameras.at(0);
      camera.name = "cam" + std::to_string(c);
      d.rig_.cameras.push_back(camera);
    }
  }
  if (d.rig_.size() != cameras)
    throw cubemap::FileFormatError(d.calibration_file_, 0,
                                   std::to_string(d.rig_.size()) + " camera(s), the folder " +
                                       std::to_string(cameras) + " (mav0/cam0 ... mav0/cam" +
                                       std::to_string(cameras - 1) + ")");

  // The first camera's frames, and each other camera's images paired with them.
  std::vector<std::vector<CameraImage>> lists;
  for (size_t c = 0; c < cameras; ++c)
    lists.push_back(read_camera_list((mav0 / ("cam" + std::to_string(c)) / "data.csv").string()));
  const std::vector<CameraImage>& first = lists[0];
  std::vector<int64_t> gaps;
  for (size_t i = 1; i < first.size(); ++i)
    gaps.push_back(first[i].timestamp_ns - first[i - 1].timestamp_ns);
  int64_t tolerance = 1000000;  // 1 ms for a single frame
  if (!gaps.empty()) {
    std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
    tolerance = gaps[gaps.size() / 2] / 4;
  }
  for (const CameraImage& image : first) {
    RigFrame frame;
    frame.timestamp_ns = image.timestamp_ns;
    frame.images.assign(cameras, std::nullopt);
    frame.images[0] = "mav0/cam0/data/" + image.file;
    d.frames_.push_back(frame);
  }
  for (size_t c = 1; c < cameras; ++c) {
    size_t unpaired = 0;
    for (const CameraImage& image : lists[c]) {
      const auto at =
          std::lower_bound(first.begin(), first.end(), image.timestamp_ns,
                           [](const CameraImage& a, int64_t t) { return a.timestamp_ns < t; });
      size_t best = first.size();
      for (auto it : {at, at == first.begin() ? at : at - 1})
        if (it != first.end() && std::llabs(it->timestamp_ns - image.timestamp_ns) <= tolerance &&
            (best == first.size() || std::llabs(it->timestamp_ns - image.timestamp_ns) <
                                         std::llabs(first[best].timestamp_ns - image.timestamp_ns)))
          best = static_cast<size_t>(it - first.begin());
      if (best == first.size() || d.frames_[best].images[c]) {
        ++unpaired;
        continue;
      }
      d.frames_[best].images[c] = "mav0/cam" + std::to_string(c) + "/data/" + image.file;
    }
    size_t missing = 0;
    for (const RigFrame& f : d.frames_) missing += f.images[c] ? 0 : 1;
    if (missing > 0)
      d.warnings_.push_back("cam" + std::to_string(c) + ": " + std::to_string(missing) +
                            " frame(s) of cam0 without its image");
    if (unpaired > 0)
      d.warnings_.push_back("cam" + std::to_string(c) + ": " + std::to_string(unpaired) +
                            " image(s) with no frame of cam0 within " +
                            std::to_string(tolerance / 1000000.0) + " ms");
  }
  for (const char* name : {"state_groundtruth_estimate0", "mocap0"}) {
    const fs::path gt = mav0 / name / "data.csv";
    std::error_code error;
    if (!fs::exists(gt, error)) continue;
    d.body_groundtruth_ = read_body_groundtruth(gt.string());
    break;
  }
  return d;
}

std::optional<Trajectory> RigDataset::camera_groundtruth(size_t camera) const {
  if (!body_groundtruth_) return std::nullopt;
  const cubemap::Rigid3d body_from_cam = rig_.cameras.at(camera).cam_from_body.inverse();
  Trajectory poses = *body_groundtruth_;
  for (StampedPose& p : poses) p.world_from_cam = p.world_from_cam * body_from_cam;
  return poses;
}

std::string RigDataset::image_path(size_t frame, size_t camera) const {
  const auto& image = frames_.at(frame).images.at(camera);
  return image ? (fs::path(folder_) / *image).string() : "";
}

GrayImage RigDataset::load_gray(size_t frame, size_t camera) const {
  const std::string list =
      (fs::path(folder_) / "mav0" / ("cam" + std::to_string(camera)) / "data.csv").string();
  const auto& image = frames_.at(frame).images.at(camera);
  const std::string when = std::to_string(frames_[frame].timestamp_ns);
  if (!image) throw cubemap::FileFormatError(list, 0, "no image at " + when + " ns");
  GrayImage gray;
  try {
    gray = read_gray_image(image_path(frame, camera));
  } catch (const ImageFileError& e) {
    throw cubemap::FileFormatError(list, 0, "image '" + *image + "': " + e.reason());
  }
  const Eigen::Vector2i size = cubemap::image_size(rig_.cameras[camera].camera);
  if (gray.image.cols != size.x() || gray.image.rows != size.y())
    throw cubemap::FileFormatError(list, 0,
                                   "image '" + *image + "' is " + std::to_string(gray.image.cols) +
                                       "x" + std::to_string(gray.image.rows) + ", the camera is " +
                                       std::to_string(size.x()) + "x" + std::to_string(size.y()));
  return gray;
}

void write_camera_rig(const std::string& path, const cubemap::CameraRig& rig) {
  const fs::path out(path);
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  std::vector<std::string> files;
  for (const cubemap::RigCamera& c : rig.cameras) {
    const bool ocam = std::holds_alternative<cubemap::OcamModel>(c.camera);
    files.push_back(out.stem().string() + "_" + c.name + (ocam ? ".txt" : ".yaml"));
    write_file_atomically((out.parent_path() / files.back()).string(),
                          cubemap::camera_file_text(c.camera));
  }
  write_file_atomically(path, cubemap::camera_rig_text(rig, files));
}

std::string rig_image_name(int64_t timestamp_ns, const std::string& extension) {
  return std::to_string(timestamp_ns) + extension;
}

void write_rig_dataset_files(const std::string& folder, const cubemap::CameraRig& rig,
                             const std::vector<RigFrame>& frames,
                             const Trajectory* body_groundtruth) {
  const fs::path top(folder), mav0 = top / "mav0";
  for (size_t c = 0; c < rig.size(); ++c) {
    fs::create_directories(mav0 / ("cam" + std::to_string(c)) / "data");
    std::ostringstream list;
    list << "#timestamp [ns],filename\n";
    for (const RigFrame& f : frames)
      if (c < f.images.size() && f.images[c])
        list << f.timestamp_ns << ',' << fs::path(*f.images[c]).filename().string() << '\n';
    write_file_atomically((mav0 / ("cam" + std::to_string(c)) / "data.csv").string(), list.str());
  }
  write_camera_rig((top / "rig.yaml").string(), rig);
  if (!body_groundtruth) return;
  std::ostringstream gt;
  gt << "#timestamp [ns], p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], "
        "q_RS_y [], q_RS_z []\n";
  gt.precision(17);
  for (const StampedPose& p : *body_groundtruth) {
    const Eigen::Quaterniond& q = p.world_from_cam.rotation;
    const Eigen::Vector3d& t = p.world_from_cam.translation;
    gt << static_cast<int64_t>(std::llround(p.timestamp * 1e9)) << ',' << t.x() << ',' << t.y()
       << ',' << t.z() << ',' << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z() << '\n';
  }
  fs::create_directories(mav0 / "mocap0");
  write_file_atomically((mav0 / "mocap0" / "data.csv").string(), gt.str());
}

}  // namespace cubemap_slam
