#pragma once

#include <cstdint>
#include <string>

#include "cubemap_slam/map/map.h"
#include "cubemap_slam/rig.h"

namespace cubemap_slam {

/// What a saved map was built with, checked against the run that loads it: the map's
/// keypoints are pixels of these faces, its descriptors live in this vocabulary's space.
struct MapProvenance {
  std::string camera;  ///< the camera as a calibration file (camera_file_text), FoV included
  std::string rig;     ///< the rig's description (rig_signature)
  int num_faces = 0;   ///< faces of the rig (FrameFeatures' grids)
  int face_size = 0;   ///< face width in pixels
  int num_levels = 0;  ///< ORB pyramid levels
  double scale_factor = 0.0;
  uint64_t vocabulary_checksum = 0;  ///< Vocabulary::checksum, 0: built without one
};

/// A map with what it was built with: the contents of a map file.
struct SavedMap {
  MapProvenance built_with;
  MapContents map;
};

/// One line naming a rig's kind and geometry ("cube, 5 faces of 480 px, margin 32"): two rigs
/// with the same signature render a camera's frames into the same face pixels.
std::string rig_signature(const Rig& rig);

/// The map file version written (older ones still read: 1, without relocalization links; 2,
/// without the atlas: one map, map 0).
inline constexpr uint32_t kMapFileVersion = 5;

/// Our binary map format (version 3, little-endian):
///   "CMMAP\0\0\0", u32 version, u64 payload size P, P payload bytes, u64 FNV-1a of every
///   byte before it.
/// The payload: the provenance (camera text, rig signature, faces, face size, levels, scale
/// factor, vocabulary checksum), the next keyframe and point ids, the active map (not before
/// version 3), the keyframes (id, frame
/// index, timestamp, cam_from_world as q and t, correction scale, parent, covisibility
/// weights, loop edges, the keyframe relocalized against (a flag, then its id; not in
/// version 1), its map of the atlas (not before version 3), keypoints as face, level, pixel
/// and angle, and their 32-byte
/// descriptors) and the map points (id, position, reference keyframe, descriptor, level,
/// face, level distance, tracking counts, observations as keyframe and keypoint). Bearings are
/// not stored: the rig gives them back (attach_bearings), bit for bit as extraction did; nor
/// are the keypoints' FAST responses (extraction's alone: they read back as 0).
/// Written atomically (write_file_atomically). `version` 1 or 2 writes what older builds wrote
/// (the relocalization links, the maps left out), for tests of reading their files.
std::string serialize_map(const SavedMap& map, uint32_t version = kMapFileVersion);
void write_map_file(const std::string& path, const SavedMap& map);

/// Reads a map file: the size, the checksum, every value's range and every link are checked
/// before anything is used; every problem is a cubemap::FileFormatError
/// "<file>: at byte B: <problem>" (or "<file>: <problem>"). The keypoints' bearings are unset
/// until attach_bearings.
SavedMap parse_map(const std::string& bytes, const std::string& name);
SavedMap read_map_file(const std::string& path);

/// Sets every keypoint's bearing from its face pixel through `rig` (the rig of the
/// provenance), as the extractor does.
void attach_bearings(MapContents& map, const Rig& rig);

}  // namespace cubemap_slam
