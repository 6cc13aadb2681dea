#pragma once

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cubemap_slam/synth/scene.h"
#include "cubemap_slam/synth/smooth_trajectory.h"

namespace cubemap_slam::synth {

/// The built-in synthetic sequences (after the paper's datasets).
enum class ScenarioKind {
  kRoom,          ///< an 8 x 6 x 3 m furnished room walked around (Lafida in_static)
  kDynamicRoom,   ///< the same with boxes moving through it (in_dynamic)
  kRotation,      ///< fast turns on the spot in a courtyard (out_rotation)
  kBlockForward,  ///< a city block driven around, camera facing forward, with a revisit (Cube-F)
  kBlockLeft,     ///< the same, camera facing left (Cube-L)
  kStraight,      ///< a straight street (the metric comparison)
  kSmallBlock,    ///< a 40 x 24 m block once around and past the start (a quick loop)
  /// The straight street with its first 80 m of buildings repeated exactly 110 m further on:
  /// look-alike places that are not the same (no loop, no relocalization between them).
  kTwinStreet,
};

std::string_view scenario_name(ScenarioKind kind);
std::optional<ScenarioKind> scenario_from_name(std::string_view name);
std::vector<ScenarioKind> all_scenarios();

/// A scene and a camera path through it, in a z-up world.
struct Scenario {
  ScenarioKind kind;
  std::shared_ptr<Scene> scene;
  std::shared_ptr<CameraPath> path;
  double duration_s = 0.0;  ///< the length of the built-in sequence
  bool loops = false;       ///< the path may run past duration_s (closed loops)
};

/// Builds a scenario; `seed` varies textures and layout details. `walk` picks the camera
/// path: 1, the built-in one; the rooms have a second walk (2) through the same room, the
/// other way round on a smaller ellipse (to localize in a map of the first). Throws
/// std::invalid_argument for a walk the scenario does not have.
Scenario make_scenario(ScenarioKind kind, unsigned seed, bool use_photographs = true, int walk = 1);

}  // namespace cubemap_slam::synth
