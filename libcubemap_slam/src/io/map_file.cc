#include "cubemap_slam/io/map_file.h"

#include <cmath>
#include <cstring>
#include <sstream>
#include <stdexcept>

#include "cubemap_slam/features/orb_descriptor.h"
#include "cubemap_slam/io/atomic_file.h"
#include "cubemap_slam/io/binary_io.h"

namespace cubemap_slam {
namespace {

constexpr char kMagic[8] = {'C', 'M', 'M', 'A', 'P', '\0', '\0', '\0'};
// Version 2 added each keyframe's relocalization link (KeyFrame::relocalized_against);
// version 1 files still load, without it. Version 3 added the atlas: each keyframe's map
// (KeyFrame::map) and the active map; older files hold one map, map 0. Version 4 added each
// keyframe's camera of the rig (KeyFrame::camera) and its rig link (a partner's base and
// pose from it, a base's partner); older files' keyframes are camera 0's, unlinked. Version
// 5 lets a base have several partners (one per camera of the rig): it lists them.
constexpr uint32_t kVersion = kMapFileVersion;
constexpr uint32_t kOldestVersion = 1;
constexpr uint32_t kMaxRigCameras = 64;

bool is_supported_version(uint32_t version) {
  return version >= kOldestVersion && version <= kVersion;
}
constexpr size_t kHeaderBytes = 8 + 4 + 8;
constexpr size_t kDescriptorBytes = kOrbDescriptorBytes;
constexpr size_t kMaxTextBytes = 1 << 20;
// The smallest records, for bounding counts by what the file can hold.
constexpr size_t kKeypointBytes = 1 + 1 + 16 + 4 + kDescriptorBytes;
constexpr size_t kKeyframeBytes = 8 + 8 + 8 + 56 + 8 + 1 + 4 + 4 + 4;
constexpr size_t kPointBytes = 8 + 24 + 8 + kDescriptorBytes + 4 + 4 + 8 + 16 + 4;

void put_pose(BinaryWriter& w, const cubemap::Rigid3d& pose) {
  for (int i = 0; i < 4; ++i) w.put<double>(pose.rotation.coeffs()[i]);
  for (int i = 0; i < 3; ++i) w.put<double>(pose.translation[i]);
}

double get_finite(BinaryReader& r, const char* what) {
  const size_t at = r.position();
  const double v = r.get<double>(what);
  if (!std::isfinite(v)) r.fail_at(at, std::string(what) + " is not a finite number");
  return v;
}

cubemap::Rigid3d get_pose(BinaryReader& r) {
  const size_t at = r.position();
  cubemap::Rigid3d pose;
  // The coefficients as they were (x, y, z, w): no normalisation, so a pose reads back bit
  // for bit.
  for (int i = 0; i < 4; ++i) pose.rotation.coeffs()[i] = get_finite(r, "a pose's rotation");
  for (int i = 0; i < 3; ++i) pose.translation[i] = get_finite(r, "a pose's translation");
  if (std::abs(pose.rotation.norm() - 1.0) > 1e-6)
    r.fail_at(at, "a pose's rotation is not a unit quaternion");
  return pose;
}

void put_keyframe(BinaryWriter& w, const KeyFrame& kf, uint32_t version) {
  w.put<uint64_t>(kf.id);
  w.put<uint64_t>(kf.frame_index);
  w.put<double>(kf.timestamp);
  put_pose(w, kf.cam_from_world);
  w.put<double>(kf.scale);
  w.put<uint8_t>(kf.parent ? 1 : 0);
  if (kf.parent) w.put<uint64_t>(*kf.parent);
  w.put<uint32_t>(static_cast<uint32_t>(kf.covisibility.size()));
  for (const auto& [other, weight] : kf.covisibility) {
    w.put<uint64_t>(other);
    w.put<int32_t>(weight);
  }
  w.put<uint32_t>(static_cast<uint32_t>(kf.loop_edges.size()));
  for (KeyFrameId other : kf.loop_edges) w.put<uint64_t>(other);
  if (version >= 2) {
    w.put<uint8_t>(kf.relocalized_against ? 1 : 0);
    if (kf.relocalized_against) w.put<uint64_t>(*kf.relocalized_against);
  }
  if (version >= 3) w.put<uint32_t>(kf.map);
  if (version >= 4) {
    w.put<uint32_t>(kf.camera);
    if (kf.camera != 0 || version == 4) {
      const std::optional<KeyFrameId> link =
          kf.camera != 0            ? kf.rig_base
          : kf.rig_partners.empty() ? std::nullopt
                                    : std::optional<KeyFrameId>(kf.rig_partners.front());
      w.put<uint8_t>(link ? 1 : 0);
      if (link) w.put<uint64_t>(*link);
    } else {
      w.put<uint32_t>(static_cast<uint32_t>(kf.rig_partners.size()));
      for (KeyFrameId partner : kf.rig_partners) w.put<uint64_t>(partner);
    }
    if (kf.camera != 0) put_pose(w, kf.cam_from_base);
  }
  const size_t n = kf.features ? kf.features->size() : 0;
  w.put<uint32_t>(static_cast<uint32_t>(n));
  for (size_t i = 0; i < n; ++i) {
    const FaceKeypoint& k = kf.features->keypoints()[i];
    w.put<uint8_t>(static_cast<uint8_t>(k.face));
    w.put<uint8_t>(static_cast<uint8_t>(k.level));
    w.put<double>(k.pixel.x());
    w.put<double>(k.pixel.y());
    w.put<float>(k.angle);
  }
  for (size_t i = 0; i < n; ++i) w.put_bytes(kf.features->descriptor(i), kDescriptorBytes);
}

KeyFrame get_keyframe(BinaryReader& r, const MapProvenance& p, uint32_t version) {
  KeyFrame kf;
  kf.id = r.get<uint64_t>("a keyframe id");
  kf.frame_index = r.get<uint64_t>("a frame index");
  kf.timestamp = get_finite(r, "a timestamp");
  kf.cam_from_world = get_pose(r);
  const size_t scale_at = r.position();
  kf.scale = get_finite(r, "a keyframe's scale");
  if (!(kf.scale > 0.0)) r.fail_at(scale_at, "a keyframe's scale is not positive");
  const size_t parent_at = r.position();
  const uint8_t has_parent = r.get<uint8_t>("the parent flag");
  if (has_parent > 1) r.fail_at(parent_at, "the parent flag must be 0 or 1");
  if (has_parent) kf.parent = r.get<uint64_t>("the parent id");
  const size_t covisible = r.get_count("the covisibility count", 12);
  for (size_t i = 0; i < covisible; ++i) {
    const KeyFrameId other = r.get<uint64_t>("a covisible keyframe");
    kf.covisibility[other] = r.get<int32_t>("a covisibility weight");
  }
  const size_t loops = r.get_count("the loop edge count", 8);
  for (size_t i = 0; i < loops; ++i) kf.loop_edges.insert(r.get<uint64_t>("a loop edge"));
  if (version >= 2) {
    const size_t flag_at = r.position();
    const uint8_t relocalized = r.get<uint8_t>("the relocalization flag");
    if (relocalized > 1) r.fail_at(flag_at, "the relocalization flag must be 0 or 1");
    if (relocalized) kf.relocalized_against = r.get<uint64_t>("the relocalization keyframe");
  }
  if (version >= 3) kf.map = r.get<uint32_t>("the keyframe's map");
  if (version >= 4) {
    const size_t camera_at = r.position();
    kf.camera = r.get<uint32_t>("the keyframe's camera");
    if (version == 4 && kf.camera > 1) r.fail_at(camera_at, "a keyframe's camera must be 0 or 1");
    if (kf.camera > kMaxRigCameras)
      r.fail_at(camera_at, "a keyframe's camera is past the rig's " +
                               std::to_string(kMaxRigCameras) + " cameras");
    if (kf.camera != 0 || version == 4) {
      const size_t link_at = r.position();
      const uint8_t linked = r.get<uint8_t>("the rig link flag");
      if (linked > 1) r.fail_at(link_at, "the rig link flag must be 0 or 1");
      if (linked) {
        const KeyFrameId link = r.get<uint64_t>("the rig link");
        if (kf.camera != 0)
          kf.rig_base = link;
        else
          kf.rig_partners.push_back(link);
      }
    } else {
      const size_t partners = r.get_count("the rig partner count", 8);
      for (size_t i = 0; i < partners; ++i)
        kf.rig_partners.push_back(r.get<uint64_t>("a rig partner"));
    }
    if (kf.camera != 0) kf.cam_from_base = get_pose(r);
  }
  const size_t n = r.get_count("the keypoint count", kKeypointBytes);
  std::vector<FaceKeypoint> keypoints(n);
  for (FaceKeypoint& k : keypoints) {
    const size_t at = r.position();
    k.face = r.get<uint8_t>("a keypoint's face");
    k.level = r.get<uint8_t>("a keypoint's level");
    if (k.face >= p.num_faces || k.level >= p.num_levels)
      r.fail_at(at, "a keypoint's face or level is out of range");
    k.pixel.x() = get_finite(r, "a keypoint's pixel");
    k.pixel.y() = get_finite(r, "a keypoint's pixel");
    // On its face or its margin: within a face's width of it.
    if ((k.pixel.array().abs() > 2.0 * p.face_size).any())
      r.fail_at(at, "a keypoint's pixel lies off its face");
    k.angle = r.get<float>("a keypoint's angle");
    if (!std::isfinite(k.angle)) r.fail_at(at, "a keypoint's angle is not a finite number");
  }
  cv::Mat descriptors(static_cast<int>(n), static_cast<int>(kDescriptorBytes), CV_8UC1);
  if (n > 0) r.get_bytes(descriptors.data, n * kDescriptorBytes, "the keypoints' descriptors");
  kf.features = std::make_shared<const FrameFeatures>(std::move(keypoints), std::move(descriptors),
                                                      p.num_faces, p.face_size);
  return kf;
}

void put_point(BinaryWriter& w, const MapPoint& p) {
  w.put<uint64_t>(p.id);
  for (int i = 0; i < 3; ++i) w.put<double>(p.position[i]);
  w.put<uint64_t>(p.reference);
  w.put_bytes(p.descriptor.data(), kDescriptorBytes);
  w.put<int32_t>(p.level);
  w.put<int32_t>(p.face);
  w.put<double>(p.level_distance);
  w.put<uint64_t>(p.visible);
  w.put<uint64_t>(p.found);
  w.put<uint32_t>(static_cast<uint32_t>(p.observations.size()));
  for (const auto& [kf, keypoint] : p.observations) {
    w.put<uint64_t>(kf);
    w.put<uint32_t>(static_cast<uint32_t>(keypoint));
  }
}

MapPoint get_point(BinaryReader& r, const MapProvenance& provenance) {
  MapPoint p;
  p.id = r.get<uint64_t>("a map point id");
  for (int i = 0; i < 3; ++i) p.position[i] = get_finite(r, "a point's position");
  p.reference = r.get<uint64_t>("a point's reference keyframe");
  r.get_bytes(p.descriptor.data(), kDescriptorBytes, "a point's descriptor");
  const size_t at = r.position();
  p.level = r.get<int32_t>("a point's level");
  p.face = r.get<int32_t>("a point's face");
  if (p.level < 0 || p.level >= provenance.num_levels || p.face < 0 ||
      p.face >= provenance.num_faces)
    r.fail_at(at, "a point's level or face is out of range");
  p.level_distance = get_finite(r, "a point's level distance");
  p.visible = r.get<uint64_t>("a point's visible count");
  p.found = r.get<uint64_t>("a point's found count");
  const size_t n = r.get_count("the observation count", 12);
  for (size_t i = 0; i < n; ++i) {
    const KeyFrameId kf = r.get<uint64_t>("an observing keyframe");
    p.observations[kf] = r.get<uint32_t>("an observed keypoint");
  }
  return p;
}

}  // namespace

std::string rig_signature(const Rig& rig) {
  std::ostringstream s;
  s.precision(17);
  s << (rig.is_cube() ? "cube" : "rectified") << ", faces";
  for (int f : rig.active_faces()) {
    const cubemap::VirtualPinhole& v = rig.faces()[f];
    s << " " << f << ": " << v.width << "x" << v.height << " f " << v.focal;
  }
  s << ", margin " << rig.margin();
  return s.str();
}

std::string serialize_map(const SavedMap& saved, uint32_t version) {
  if (!is_supported_version(version))
    throw std::invalid_argument("serialize_map: no map file version " + std::to_string(version));
  BinaryWriter w;
  size_t estimate = 1024 + saved.map.points.size() * (kPointBytes + 5 * 12);
  for (const KeyFrame& kf : saved.map.keyframes)
    estimate += kKeyframeBytes + 12 * kf.covisibility.size() +
                (kf.features ? kf.features->size() * kKeypointBytes : 0);
  w.bytes().reserve(estimate);
  w.put_bytes(kMagic, 8);
  w.put<uint32_t>(version);
  w.put<uint64_t>(0);  // the payload size, set below
  const MapProvenance& p = saved.built_with;
  w.put_string(p.camera);
  w.put_string(p.rig);
  w.put<int32_t>(p.num_faces);
  w.put<int32_t>(p.face_size);
  w.put<int32_t>(p.num_levels);
  w.put<double>(p.scale_factor);
  w.put<uint64_t>(p.vocabulary_checksum);
  const MapContents& m = saved.map;
  w.put<uint64_t>(m.next_keyframe_id);
  w.put<uint64_t>(m.next_point_id);
  if (version >= 3) w.put<uint32_t>(m.active_map);
  w.put<uint32_t>(static_cast<uint32_t>(m.keyframes.size()));
  for (const KeyFrame& kf : m.keyframes) put_keyframe(w, kf, version);
  w.put<uint32_t>(static_cast<uint32_t>(m.points.size()));
  for (const MapPoint& point : m.points) put_point(w, point);
  std::string& bytes = w.bytes();
  const uint64_t payload = bytes.size() - kHeaderBytes;
  std::memcpy(bytes.data() + 12, &payload, sizeof(payload));
  w.put<uint64_t>(fnv1a(bytes.data(), bytes.size()));
  return std::move(bytes);
}

void write_map_file(const std::string& path, const SavedMap& map) {
  write_file_atomically(path, serialize_map(map));
}

SavedMap parse_map(const std::string& bytes, const std::string& name) {
  if (bytes.size() < 8 || std::memcmp(bytes.data(), kMagic, 8) != 0)
    throw cubemap::FileFormatError(name, 0, "not a cubemap_slam map file (no CMMAP header)");
  BinaryReader head(bytes, 8, bytes.size(), name);
  const uint32_t version = head.get<uint32_t>("the version");
  if (!is_supported_version(version))
    head.fail_at(8, "version " + std::to_string(version) + " is not supported (" +
                        std::to_string(kOldestVersion) + " to " + std::to_string(kVersion) +
                        " are)");
  const uint64_t payload = head.get<uint64_t>("the payload size");
  if (payload > bytes.size() || bytes.size() - kHeaderBytes < 8 ||
      payload > bytes.size() - kHeaderBytes - 8) {
    head.fail_at(bytes.size(), "truncated: the header announces " +
                                   std::to_string(kHeaderBytes + payload + 8) +
                                   " bytes, the file has " + std::to_string(bytes.size()));
  }
  const size_t end = kHeaderBytes + payload;
  if (bytes.size() > end + 8) head.fail_at(end + 8, "unexpected bytes after the checksum");
  uint64_t stored;
  std::memcpy(&stored, bytes.data() + end, sizeof(stored));
  if (stored != fnv1a(bytes.data(), end))
    head.fail_at(end, "checksum mismatch: the file is damaged");

  BinaryReader r(bytes, kHeaderBytes, end, name);
  SavedMap saved;
  MapProvenance& p = saved.built_with;
  p.camera = r.get_string("the camera", kMaxTextBytes);
  p.rig = r.get_string("the rig", kMaxTextBytes);
  const size_t rig_at = r.position();
  p.num_faces = r.get<int32_t>("the number of faces");
  p.face_size = r.get<int32_t>("the face size");
  p.num_levels = r.get<int32_t>("the pyramid levels");
  p.scale_factor = get_finite(r, "the scale factor");
  if (p.num_faces < 1 || p.num_faces > 6 || p.face_size < 1 || p.face_size > 1 << 16 ||
      p.num_levels < 1 || p.num_levels > 32 || !(p.scale_factor > 1.0))
    r.fail_at(rig_at, "the rig's faces, face size, levels or scale factor are out of range");
  p.vocabulary_checksum = r.get<uint64_t>("the vocabulary checksum");
  MapContents& m = saved.map;
  m.next_keyframe_id = r.get<uint64_t>("the next keyframe id");
  m.next_point_id = r.get<uint64_t>("the next point id");
  if (version >= 3) m.active_map = r.get<uint32_t>("the active map");
  const size_t keyframes = r.get_count("the keyframe count", kKeyframeBytes);
  m.keyframes.reserve(keyframes);
  for (size_t i = 0; i < keyframes; ++i) {
    const size_t at = r.position();
    m.keyframes.push_back(get_keyframe(r, p, version));
    if (i > 0 && m.keyframes[i].id <= m.keyframes[i - 1].id)
      r.fail_at(at, "keyframe ids do not ascend");
  }
  const size_t points = r.get_count("the point count", kPointBytes);
  m.points.reserve(points);
  for (size_t i = 0; i < points; ++i) {
    const size_t at = r.position();
    m.points.push_back(get_point(r, p));
    if (i > 0 && m.points[i].id <= m.points[i - 1].id) r.fail_at(at, "point ids do not ascend");
  }
  if (r.remaining() != 0) r.fail("unexpected bytes after the map points");
  // The links, checked the way the map will take them.
  try {
    check_map_contents(m);
  } catch (const std::invalid_argument& e) {
    throw cubemap::FileFormatError(name, 0,
                                   std::string("the map does not hang together: ") + e.what());
  }
  return saved;
}

SavedMap read_map_file(const std::string& path) {
  return parse_map(read_whole_file(path, "map file"), path);
}

void attach_bearings(MapContents& map, const Rig& rig) {
  for (KeyFrame& kf : map.keyframes) {
    if (!kf.features) continue;
    std::vector<FaceKeypoint> keypoints = kf.features->keypoints();
    for (FaceKeypoint& k : keypoints) k.bearing = rig.faces()[k.face].unproject(k.pixel);
    kf.features = std::make_shared<const FrameFeatures>(
        std::move(keypoints), kf.features->descriptors(), static_cast<int>(rig.faces().size()),
        rig.faces().front().width);
  }
}

}  // namespace cubemap_slam
