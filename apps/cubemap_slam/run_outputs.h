#pragma once

#include <optional>
#include <string>
#include <vector>

#include "cubemap_slam/slam_system.h"

namespace cubemap_cli {

/// One frame of a run, as stats.json lists it.
struct FrameRecord {
  uint64_t index = 0;
  double timestamp = 0.0;
  std::string state;
  std::string event = "none";  ///< TrackingEvent's name
  size_t tracked_points = 0;
  size_t keypoints = 0;
  bool keyframe = false;
  uint32_t map = 0;  ///< the map of the atlas it was posed in (when tracked)
  double decode_s = 0.0;
  cubemap_slam::FrameTiming timing;
  /// Wall time from the previous frame's end to this one's (decoding and the front end run
  /// ahead on a worker, so this is the longer of the stages, not their sum).
  double wall_s = 0.0;
  /// CPU time of the whole process (every thread) over that same interval.
  double cpu_s = 0.0;
  double rss_mb = 0.0;  ///< resident memory after the frame
  /// With --realtime: from the frame's arrival (its timestamp after the first frame's, on the
  /// run's clock) to the end of its tracking.
  std::optional<double> lag_s;
  std::string note;  ///< why the frame was not tracked, when it was not
};

/// With --realtime, how late tracking finished the frames after their arrival: the median,
/// p95 and largest lag, the mean over the first and the last quarter of the frames (a growing
/// lag shows as the second above the first), the frame period (median timestamp step) and
/// the frames later than one period. Seconds.
struct RealtimeLag {
  double frame_period = 0.0, median = 0.0, p95 = 0.0, largest = 0.0;
  double first_quarter_mean = 0.0, last_quarter_mean = 0.0;
  size_t frames = 0, later_than_a_period = 0;
};
/// The lag of the frames that have one (nullopt when none has: not a --realtime run).
std::optional<RealtimeLag> realtime_lag(const std::vector<FrameRecord>& frames);

/// stats.json's "realtime": RealtimeLag in milliseconds, or {"enabled": false}.
std::string realtime_json(const std::vector<FrameRecord>& frames);

/// How many of the frames were tracked in map `map` of the atlas.
size_t tracked_in_map(const std::vector<FrameRecord>& frames, uint32_t map);

/// What a run writes into its output folder, each file atomically: trajectory.txt (TUM, every
/// frame tracked in the main map of the atlas, as the final map places it),
/// trajectory_online.txt (the same as tracking estimated it then), keyframes.txt (TUM),
/// map.ply (the main map's points coloured by the face they were first seen on),
/// trajectory_map<N>.txt for each other map of the atlas (in its own frame) and stats.json
/// (per frame and totals, and the atlas' maps).
void write_run_outputs(const std::string& folder, const cubemap_slam::SlamSystem& system,
                       const std::vector<FrameRecord>& frames, const std::string& extra_json);

/// stats.json's "loop_closing" member: counts, rejections by reason, time per stage, loops.
std::string loop_closing_json(const cubemap_slam::SlamSystem& system);
/// "final_bundle": what the global BA at the run's end did (FinalBundleStats).
std::string final_bundle_json(const cubemap_slam::SlamSystem& system);

/// The totals of stats.json: tracked frames, mean tracked points, keyframes, map points,
/// median and mean time per frame, as one JSON object body.
std::string run_totals_json(const cubemap_slam::SlamSystem& system,
                            const std::vector<FrameRecord>& frames);

}  // namespace cubemap_cli
