#include "run_outputs.h"

#include "memory_usage.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "cubemap_slam/io/atomic_file.h"

namespace cubemap_cli {
using namespace cubemap_slam;

namespace {

// A colour per face id (BGR-free: PLY takes RGB).
constexpr unsigned char kFaceColours[6][3] = {{230, 80, 60},  {60, 170, 80},  {70, 110, 230},
                                              {230, 190, 40}, {170, 80, 200}, {60, 200, 210}};

std::string map_ply(const Map& map, MapId which) {
  std::ostringstream body;
  size_t n = 0;
  for (MapPointId id : map.map_point_ids(which)) {
    const auto p = map.map_point(id);
    if (!p) continue;
    const int face = p->face;
    const unsigned char* c = kFaceColours[std::clamp(face, 0, 5)];
    char line[160];
    std::snprintf(line, sizeof(line), "%.6f %.6f %.6f %d %d %d %d %zu\n", p->position.x(),
                  p->position.y(), p->position.z(), c[0], c[1], c[2], face, p->observations.size());
    body << line;
    ++n;
  }
  std::ostringstream out;
  out << "ply\nformat ascii 1.0\ncomment cubemap_slam map points: colour and face = the cube "
         "face of the first observation\nelement vertex "
      << n
      << "\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\n"
         "property uchar green\nproperty uchar blue\nproperty uchar face\n"
         "property int observations\nend_header\n"
      << body.str();
  return out.str();
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + v.size() / 2;
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

std::string loop_closing_json(const SlamSystem& system) {
  std::ostringstream j;
  j << "\"loop_closing\": {\"enabled\": " << (system.loop_closing() ? "true" : "false");
  if (system.loop_closing()) {
    const LoopClosingStats l = system.loop_closing_stats();
    char text[720];
    std::snprintf(
        text, sizeof(text),
        ", \"keyframes_checked\": %zu, \"detected\": %zu, \"accepted\": %zu, "
        "\"rejected\": %zu, \"global_bundle_adjustments\": %zu, "
        "\"global_bundle_adjustments_stopped\": %zu, \"global_bundle_scale_change\": %.6f, "
        "\"detection_ms_per_keyframe\": %.3f, "
        "\"sim3_ms_per_keyframe\": %.3f, \"correction_ms\": %.3f, "
        "\"essential_graph_ms\": %.3f, \"global_bundle_ms\": %.3f, "
        "\"longest_mapping_pause_ms\": %.3f",
        l.keyframes, l.detected, l.accepted, l.rejected, l.global_bundle_adjustments,
        l.global_bundle_adjustments_stopped, l.global_bundle_scale_change,
        l.keyframes ? 1e3 * l.detection_seconds / l.keyframes : 0.0,
        l.keyframes ? 1e3 * l.sim3_seconds / l.keyframes : 0.0, 1e3 * l.correction_seconds,
        1e3 * l.essential_graph_seconds, 1e3 * l.global_bundle_seconds,
        1e3 * l.longest_mapping_pause_seconds);
    j << text << ", \"rejections\": {";
    size_t k = 0;
    for (const auto& [reason, n] : l.rejections)
      j << (k++ ? ", " : "") << "\"" << reason << "\": " << n;
    j << "}, \"loops\": [";
    for (size_t i = 0; i < l.loops.size(); ++i) {
      const ClosedLoop& c = l.loops[i];
      j << (i ? ", " : "") << "{\"keyframe\": " << c.keyframe << ", \"frame\": " << c.frame_index
        << ", \"loop_keyframe\": " << c.loop_keyframe << ", \"loop_frame\": " << c.loop_frame_index
        << ", \"inliers\": " << c.inliers << ", \"scale\": " << c.scale
        << ", \"rigid\": " << (c.rigid ? "true" : "false") << ", \"neighbour_matches\": [";
      for (size_t n = 0; n < c.neighbour_matches.size(); ++n)
        j << (n ? ", " : "") << c.neighbour_matches[n];
      const cubemap::Similarity3d& r = c.keyframe_from_loop_keyframe;
      const Eigen::Vector4d q = r.rotation.coeffs();
      j << "], \"keyframe_from_loop_keyframe\": {\"rotation_xyzw\": [" << q[0] << ", " << q[1]
        << ", " << q[2] << ", " << q[3] << "], \"translation\": [" << r.translation.x() << ", "
        << r.translation.y() << ", " << r.translation.z() << "], \"scale\": " << r.scale << "}}";
    }
    j << "]";
  }
  j << "}";
  return j.str();
}

std::string final_bundle_json(const SlamSystem& system) {
  const FinalBundleStats f = system.final_bundle_stats();
  char text[400];
  std::snprintf(text, sizeof(text),
                "\"final_bundle\": {\"enabled\": %s, \"ran\": %s, \"success\": %s, "
                "\"iterations\": %d, \"keyframes\": %zu, \"points\": %zu, "
                "\"initial_cost\": %.6g, \"final_cost\": %.6g, \"scale_change\": %.6f, "
                "\"outlier_observations\": %zu, \"ms\": %.3f}",
                system.final_bundle_adjustment() ? "true" : "false", f.ran ? "true" : "false",
                f.success ? "true" : "false", f.iterations, f.keyframes, f.points, f.initial_cost,
                f.final_cost, f.scale_change, f.outlier_observations, 1e3 * f.seconds);
  return text;
}

std::string run_totals_json(const SlamSystem& system, const std::vector<FrameRecord>& frames) {
  size_t tracked = 0, tracked_points = 0, keyframes_inserted = 0;
  std::vector<double> totals, remap, features, tracking, wall;
  double cpu = 0.0;
  double longest_tracking = 0.0;
  size_t waits = 0;  // frames after which tracking waited for mapping
  double mapping_wait = 0.0;
  for (const FrameRecord& f : frames) {
    if (f.state == "ok") {
      ++tracked;
      tracked_points += f.tracked_points;
    }
    keyframes_inserted += f.keyframe;
    totals.push_back(f.decode_s + f.timing.total());
    remap.push_back(f.timing.remap);
    features.push_back(f.timing.features);
    tracking.push_back(f.timing.tracking);
    if (f.wall_s > 0.0) wall.push_back(f.wall_s);
    cpu += f.cpu_s;
    longest_tracking = std::max(longest_tracking, f.timing.tracking);
    waits += f.timing.mapping_wait > 0.0;
    mapping_wait += f.timing.mapping_wait;
  }
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / v.size();
  };
  const LocalMappingStats m = system.mapping_stats();
  auto per_keyframe = [&](double seconds) {
    return m.keyframes ? 1e3 * seconds / m.keyframes : 0.0;
  };
  std::vector<double> sorted_wall = wall;
  std::sort(sorted_wall.begin(), sorted_wall.end());
  const double p95_wall =
      sorted_wall.empty() ? 0.0 : sorted_wall[(sorted_wall.size() - 1) * 95 / 100];
  std::vector<double> keyframe_ms = m.keyframe_seconds, keyframe_cpu_ms = m.keyframe_cpu_seconds;
  for (double& k : keyframe_ms) k *= 1e3;
  for (double& k : keyframe_cpu_ms) k *= 1e3;
  char text[2048];
  std::snprintf(
      text, sizeof(text),
      "\"frames\": %zu, \"tracked_frames\": %zu, \"tracked_percent\": %.3f, "
      "\"mean_tracked_points\": %.1f, \"keyframes\": %zu, \"keyframes_inserted\": %zu, "
      "\"map_points\": %zu, \"median_frame_ms\": %.3f, \"mean_frame_ms\": %.3f, "
      "\"median_remap_ms\": %.3f, \"median_features_ms\": %.3f, \"median_tracking_ms\": %.3f, "
      "\"max_tracking_ms\": %.3f, \"median_wall_ms\": %.3f, \"p95_wall_ms\": %.3f, "
      "\"mean_wall_ms\": %.3f, \"cpu_ms_per_frame\": %.3f, "
      "\"mapping\": {\"keyframes\": %zu, \"median_keyframe_ms\": %.3f, "
      "\"median_keyframe_cpu_ms\": %.3f, \"points_created\": %zu, "
      "\"points_culled\": %zu, "
      "\"fused\": %zu, \"outlier_observations\": %zu, \"keyframes_culled\": %zu, "
      "\"bundle_adjustments\": %zu, \"mean_keyframe_ms\": %.3f, \"creation_ms\": %.3f, "
      "\"fusion_ms\": %.3f, \"bundle_ms\": %.3f, \"culling_ms\": %.3f, \"database_ms\": %.3f}, "
      "\"database_keyframes\": %zu, \"peak_rss_mb\": %.1f, "
      "\"frames_waiting_for_mapping\": %zu, \"mapping_wait_ms\": %.3f",
      frames.size(), tracked, frames.empty() ? 0.0 : 100.0 * tracked / frames.size(),
      tracked ? static_cast<double>(tracked_points) / tracked : 0.0, system.map().num_keyframes(),
      keyframes_inserted, system.map().num_map_points(), 1e3 * median(totals), 1e3 * mean(totals),
      1e3 * median(remap), 1e3 * median(features), 1e3 * median(tracking), 1e3 * longest_tracking,
      1e3 * median(wall), 1e3 * p95_wall, 1e3 * mean(wall),
      frames.empty() ? 0.0 : 1e3 * cpu / frames.size(), m.keyframes, median(keyframe_ms),
      median(keyframe_cpu_ms), m.points_created, m.points_culled, m.fused, m.outlier_observations,
      m.keyframes_culled, m.bundle_adjustments, per_keyframe(m.seconds),
      per_keyframe(m.creation_seconds), per_keyframe(m.fusion_seconds),
      per_keyframe(m.bundle_seconds), per_keyframe(m.culling_seconds),
      per_keyframe(m.database_seconds), system.database() ? system.database()->size() : size_t{0},
      peak_resident_mb(), waits, 1e3 * mapping_wait);
  return text;
}

std::optional<RealtimeLag> realtime_lag(const std::vector<FrameRecord>& frames) {
  std::vector<double> lags, steps;
  std::optional<double> previous_t;
  for (const FrameRecord& f : frames) {
    if (!f.lag_s) continue;
    lags.push_back(*f.lag_s);
    if (previous_t) steps.push_back(f.timestamp - *previous_t);
    previous_t = f.timestamp;
  }
  if (lags.empty()) return std::nullopt;
  RealtimeLag r;
  r.frames = lags.size();
  r.frame_period = median(steps);
  for (double lag : lags) r.later_than_a_period += lag > r.frame_period;
  auto mean_of = [&](size_t begin, size_t end) {
    double sum = 0.0;
    for (size_t i = begin; i < end; ++i) sum += lags[i];
    return sum / static_cast<double>(end - begin);
  };
  const size_t quarter = std::max<size_t>(1, lags.size() / 4);
  r.first_quarter_mean = mean_of(0, quarter);
  r.last_quarter_mean = mean_of(lags.size() - quarter, lags.size());
  std::vector<double> sorted = lags;
  std::sort(sorted.begin(), sorted.end());
  r.median = sorted[sorted.size() / 2];
  r.p95 = sorted[(sorted.size() - 1) * 95 / 100];
  r.largest = sorted.back();
  return r;
}

std::string realtime_json(const std::vector<FrameRecord>& frames) {
  const std::optional<RealtimeLag> r = realtime_lag(frames);
  if (!r) return "\"realtime\": {\"enabled\": false}";
  char text[400];
  std::snprintf(text, sizeof(text),
                "\"realtime\": {\"enabled\": true, \"frames\": %zu, \"frame_period_ms\": %.3f, "
                "\"median_lag_ms\": %.3f, \"p95_lag_ms\": %.3f, \"max_lag_ms\": %.3f, "
                "\"frames_later_than_a_period\": %zu, \"mean_lag_first_quarter_ms\": %.3f, "
                "\"mean_lag_last_quarter_ms\": %.3f}",
                r->frames, 1e3 * r->frame_period, 1e3 * r->median, 1e3 * r->p95, 1e3 * r->largest,
                r->later_than_a_period, 1e3 * r->first_quarter_mean, 1e3 * r->last_quarter_mean);
  return text;
}

namespace {

std::string json_string(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}

/// Whether the rig set the main map's unit from its start: one of its first two instants (the
/// initial pair; the first is never culled) has partner keyframes: a stereo start, the rig's
/// own, or a monocular start scaled by the partners' stereo depths. A monocular start the
/// partners could not scale keeps its own unit, even with partner keyframes joining later (a
/// dual360 rig walking: with them BA left the scale 5 % off in a room, 60 % outdoors).
bool scale_fixed_by_rig(const SlamSystem& system) {
  int instants = 0;
  for (KeyFrameId id : system.map().keyframe_ids(system.main_map())) {  // ascending
    const auto kf = system.map().keyframe(id);
    if (!kf || kf->camera != 0) continue;
    if (!kf->rig_partners.empty()) return true;
    if (++instants == 2) break;
  }
  return false;
}

/// stats.json's "atlas": the maps left at the end (the main one first: the run's map), with
/// their keyframes, points and tracked frames, how many maps tracking started, and the
/// merges (the frames of the two keyframes that matched, the map moved and the one it joined).
std::string atlas_json(const SlamSystem& system, const std::vector<FrameRecord>& frames) {
  const MapId main = system.main_map();
  std::vector<MapId> maps = system.maps();
  std::stable_partition(maps.begin(), maps.end(), [&](MapId m) { return m == main; });
  size_t started = 1;
  for (const FrameRecord& f : frames) started += f.event == "new-map";
  std::ostringstream json;
  const LoopClosingStats l = system.loop_closing_stats();
  json << "\"atlas\": {\"maps_started\": " << started << ", \"maps_merged\": " << l.merges.size()
       << ", \"maps_left\": " << maps.size() << ", \"main_map\": " << main << ", \"merges\": [";
  for (size_t i = 0; i < l.merges.size(); ++i) {
    const MergedMaps& m = l.merges[i];
    json << (i ? ", " : "") << "{\"frame\": " << m.frame_index
         << ", \"other_frame\": " << m.other_frame_index << ", \"moved\": " << m.moved
         << ", \"into\": " << m.into << ", \"moved_keyframes\": " << m.moved_keyframes
         << ", \"inliers\": " << m.inliers << ", \"fused\": " << m.fused
         << ", \"scale\": " << m.scale << ", \"rigid\": " << (m.rigid ? "true" : "false")
         << ", \"ms\": " << 1e3 * m.seconds << "}";
  }
  json << "], \"merges_detected\": " << l.merges_detected << ", \"merge_rejections\": {";
  size_t k = 0;
  for (const auto& [reason, n] : l.merge_rejections)
    json << (k++ ? ", " : "") << "\"" << reason << "\": " << n;
  json << "}, \"maps\": [";
  for (size_t i = 0; i < maps.size(); ++i) {
    json << (i ? ", " : "") << "{\"map\": " << maps[i]
         << ", \"keyframes\": " << system.map().num_keyframes(maps[i])
         << ", \"map_points\": " << system.map().num_map_points(maps[i])
         << ", \"tracked_frames\": " << tracked_in_map(frames, maps[i]) << "}";
  }
  json << "]}";
  return json.str();
}

/// stats.json's "keyframes": per keyframe of the final map its frame and the frames of the
/// keyframes it shares at least kLinkPoints map points with (how a revisit joined the map).
std::string keyframe_links_json(const cubemap_slam::Map& map) {
  constexpr int kLinkPoints = 15;
  std::map<cubemap_slam::KeyFrameId, cubemap_slam::KeyFrame> keyframes;
  for (const cubemap_slam::KeyFrameId id : map.keyframe_ids())
    if (std::optional<cubemap_slam::KeyFrame> kf = map.keyframe(id))
      keyframes.emplace(id, std::move(*kf));
  std::ostringstream json;
  json << "\"keyframes\": [";
  bool first = true;
  for (const auto& [id, kf] : keyframes) {
    json << (first ? "\n    " : ",\n    ") << "{\"frame\": " << kf.frame_index
         << ", \"linked_frames\": [";
    first = false;
    bool first_link = true;
    for (const auto& [neighbour, shared] : kf.covisibility) {
      const auto other = keyframes.find(neighbour);
      if (shared < kLinkPoints || other == keyframes.end()) continue;
      json << (first_link ? "" : ", ") << other->second.frame_index;
      first_link = false;
    }
    json << "]}";
  }
  json << "\n  ]";
  return json.str();
}

}  // namespace

size_t tracked_in_map(const std::vector<FrameRecord>& frames, uint32_t map) {
  return static_cast<size_t>(std::count_if(frames.begin(), frames.end(), [&](const FrameRecord& f) {
    return f.state == "ok" && f.map == map;
  }));
}

void write_run_outputs(const std::string& folder, const SlamSystem& system,
                       const std::vector<FrameRecord>& frames, const std::string& extra_json) {
  const std::filesystem::path out(folder);
  write_tum_trajectory((out / "trajectory.txt").string(), system.trajectory());
  write_tum_trajectory((out / "trajectory_online.txt").string(), system.online_trajectory());
  write_tum_trajectory((out / "keyframes.txt").string(), system.keyframe_trajectory());
  const MapId main = system.main_map();
  write_file_atomically((out / "map.ply").string(), map_ply(system.map(), main));
  for (const MapId m : system.maps())
    if (m != main)
      write_tum_trajectory((out / ("trajectory_map" + std::to_string(m) + ".txt")).string(),
                           system.trajectory(m));
  std::ostringstream json;
  json << "{\n  \"totals\": {" << run_totals_json(system, frames) << "},\n  "
       << loop_closing_json(system) << ",\n  " << final_bundle_json(system) << ",\n  "
       << atlas_json(system, frames) << ",\n  "
       << realtime_json(frames)
       // A monocular map's scale is its initialization's, arbitrary; a stereo initialization
       // of the main map (a partner keyframe in it) made it metric.
       << ",\n  \"scale\": {\"fixed_by_rig\": " << (scale_fixed_by_rig(system) ? "true" : "false")
       << ", \"cameras\": " << (system.num_partners() + 1)
       << ", \"cube_directions\": " << system.cube_directions() << "}";
  if (!extra_json.empty()) json << ",\n  " << extra_json;
  json << ",\n  \"mapping_keyframe_ms\": [";
  const std::vector<double> keyframe_seconds = system.mapping_stats().keyframe_seconds;
  for (size_t i = 0; i < keyframe_seconds.size(); ++i) {
    char ms[32];
    std::snprintf(ms, sizeof(ms), "%s%.3f", i ? ", " : "", 1e3 * keyframe_seconds[i]);
    json << ms;
  }
  json << "]";
  json << ",\n  " << keyframe_links_json(system.map());
  json << ",\n  \"per_frame\": [";
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameRecord& f = frames[i];
    char line[480];
    std::snprintf(
        line, sizeof(line),
        "%s\n    {\"index\": %llu, \"t\": %.6f, \"state\": \"%s\", \"event\": \"%s\", "
        "\"tracked_points\": "
        "%zu, \"keypoints\": %zu, \"keyframe\": %s, \"map\": %u, \"decode_ms\": %.3f, "
        "\"remap_ms\": %.3f, \"features_ms\": %.3f, \"tracking_ms\": %.3f, "
        "\"mapping_wait_ms\": %.3f, \"wall_ms\": %.3f, \"cpu_ms\": %.3f, \"rss_mb\": %.1f}",
        i ? "," : "", static_cast<unsigned long long>(f.index), f.timestamp, f.state.c_str(),
        f.event.c_str(), f.tracked_points, f.keypoints, f.keyframe ? "true" : "false", f.map,
        1e3 * f.decode_s, 1e3 * f.timing.remap, 1e3 * f.timing.features, 1e3 * f.timing.tracking,
        1e3 * f.timing.mapping_wait, 1e3 * f.wall_s, 1e3 * f.cpu_s, f.rss_mb);
    json << line;
    if (f.lag_s || !f.note.empty()) {
      json.seekp(-1, std::ios_base::cur);  // the record's closing brace
      if (f.lag_s) {
        char lag[48];
        std::snprintf(lag, sizeof(lag), ", \"lag_ms\": %.3f", 1e3 * *f.lag_s);
        json << lag;
      }
      if (!f.note.empty()) json << ", \"note\": " << json_string(f.note);
      json << "}";
    }
  }
  json << "\n  ]\n}\n";
  write_file_atomically((out / "stats.json").string(), json.str());
}

}  // namespace cubemap_cli
