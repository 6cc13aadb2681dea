#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "cubemap_slam/synth/camera_effects.h"
#include "cubemap_slam/synth/fisheye_renderer.h"
#include "cubemap_slam/synth/scenarios.h"

namespace cubemap_slam::synth {

/// Where a random sequence is filmed.
enum class Environment {
  kCityBlock,  ///< streets around a block of random buildings, parked boxes, alleys and gaps
  kRoom,       ///< a furnished room of random size with windows, walked around
};

/// Which way the camera looks relative to the direction of travel (before tilt and roll).
enum class Mounting { kForward, kLeft, kRight, kBackward };

std::string_view environment_name(Environment e);
std::string_view mounting_name(Mounting m);

/// The real-camera effects of a random sequence, each on its own switch (the values that
/// leave an effect off are the defaults).
struct CameraEffects {
  ExposureSchedule exposure;       ///< smooth drift and abrupt gain steps (off: none)
  double gamma = 1.0;              ///< response curve (1: linear)
  int motion_blur_samples = 1;     ///< sub-frame poses averaged (1: no blur)
  double exposure_s = 0.0;         ///< the time those poses span
  double rolling_shutter_s = 0.0;  ///< top to bottom row readout (0: global shutter)
  double noise_sigma = 1.5;        ///< sensor noise, gray levels
  int jpeg_quality = 0;            ///< frames stored as JPEG of this quality (0: PNG)
  double vignetting = 0.3;         ///< brightness lost at the edge of the field of view
};

/// A random sequence: the scene, the camera's path through it, the mounting, the effects,
/// and where the path comes back to ground it saw before. Everything follows from the seed;
/// the textures also from the photographs installed (texture_pool_files), from a stream of
/// their own, so that the rest is the same on every machine.
struct RandomSequence {
  unsigned seed = 0;
  Environment environment = Environment::kCityBlock;
  Mounting mounting = Mounting::kForward;
  double pitch_rad = 0.0;  ///< tilt of the mounting, positive looks up
  double roll_rad = 0.0;   ///< roll of the mounting about the optical axis
  double speed_mps = 0.0;
  double fps = 30.0;
  /// The path runs around a closed loop; loop_time_s is one time around. The sequence
  /// revisits where duration_s > loop_time_s: at time t >= loop_time_s the camera is where
  /// it was at t - loop_time_s.
  double loop_time_s = 0.0;
  double peak_turn_rate_rad_s = 0.0;  ///< the largest yaw rate along the path (measured)
  Scenario scenario;                  ///< scene, path and duration_s
  CameraEffects effects;
  RenderOptions render;  ///< what the renderer does of the effects (blur, rolling shutter...)

  double duration_s() const { return scenario.duration_s; }
  bool revisits() const { return scenario.duration_s > loop_time_s; }
  int frame_count() const;
};

/// Draws a random sequence from `seed`: environment, layout, textures (random crops of the
/// texture pool's photographs and procedural ones), mounting (forward, sideways, backward,
/// tilted by up to 40 degrees, rolled), speed (walking to driving, 1 to 10 m/s), turn rates
/// up to 90 deg/s, 10 to 30 frames/s, 20 to 45 s, with or without a revisit, and each camera
/// effect on by chance. `texture_files`: the photographs to draw from (texture_pool_files(),
/// or none for procedural textures only). `texture_side`: the procedural textures' size (the
/// draw does not depend on it; small ones make quick tests).
RandomSequence make_random_sequence(unsigned seed, const std::vector<std::string>& texture_files,
                                    int texture_side = 1024);

/// The sequence's parameters as a JSON object (sequence.json of a rendered dataset), with
/// the revisit as time ranges: {"first_s": [0, d - L], "again_s": [L, d]}.
std::string random_sequence_json(const RandomSequence& sequence);

}  // namespace cubemap_slam::synth
