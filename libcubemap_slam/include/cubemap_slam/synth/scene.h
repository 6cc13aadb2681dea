#pragma once

#include <Eigen/Core>
#include <functional>
#include <memory>
#include <vector>

#include "cubemap/rigid3.h"
#include "cubemap_slam/synth/texture.h"

namespace cubemap_slam::synth {

/// A textured rectangle: points origin + a * axis_u + b * axis_v, 0 <= a <= size_u,
/// 0 <= b <= size_v (metres); texel (a, b) / texel_size of its texture. Seen from both sides.
struct TexturedQuad {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX();  ///< unit
  Eigen::Vector3d axis_v = Eigen::Vector3d::UnitY();  ///< unit, perpendicular to axis_u
  double size_u = 1.0, size_v = 1.0;
  int texture = 0;
  double texel_size = 0.015;  ///< metres per texel
  float gain = 1.0f;          ///< brightness factor
  float offset = 0.0f;        ///< added after the gain (a constant-colour marker: gain 0)
  int motion = -1;            ///< index into Scene::motions, -1: static (world coordinates)
  /// Seen only from the side axis_u x axis_v points to (faces of closed boxes: their back
  /// faces are hidden behind their front faces anyway, so they are skipped per frame).
  bool one_sided = false;
};

/// Metres per texel of the outdoor scenes' ground and facades (rooms use finer ones).
constexpr double kGroundTexel = 0.02;
constexpr double kFacadeTexel = 0.025;

/// The rectangle origin + a axis_u + b axis_v (0 <= a <= size_u, 0 <= b <= size_v) with
/// `texture` at `texel_size` metres per texel; the other fields at their defaults.
TexturedQuad textured_rectangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& axis_u,
                                const Eigen::Vector3d& axis_v, double size_u, double size_v,
                                int texture, double texel_size);

/// What a ray hits.
struct RayHit {
  double distance = 0.0;
  float intensity = 0.0f;
};

/// Textured planar surfaces, some of them moving, and a sky for rays that hit nothing.
class Scene {
 public:
  std::vector<Texture> textures;
  std::vector<TexturedQuad> quads;
  /// world_from_object(t) of each moving object; its quads are in object coordinates.
  std::vector<std::function<cubemap::Rigid3d(double)>> motions;
  float sky_intensity = 200.0f;

  void add_quad(const TexturedQuad& quad) { quads.push_back(quad); }
  /// Five or six faces of a box centred at `center` with half extents, turned by `yaw`
  /// about the world z axis (z up); `with_bottom` false leaves out the face at -z (a box
  /// standing on the ground). Faces are one-sided with outward normals.
  void add_box(const Eigen::Vector3d& center, const Eigen::Vector3d& half_size, double yaw,
               int texture, double texel_size, int motion = -1, bool with_bottom = false,
               float gain = 1.0f);

  /// The quads in world coordinates at time t, seen from one viewpoint, ready to cast rays.
  class Snapshot {
   public:
    /// Nearest hit along viewpoint + s * direction (direction unit) with s > near; the
    /// texture is filtered for a footprint of `angular_size` radians per sample. False: sky.
    /// `hint` (in/out) is the plane to try first, e.g. the one the previous ray hit.
    bool cast(const Eigen::Vector3d& direction, double angular_size, int* hint, RayHit* hit) const;

    /// The same quads seen from another viewpoint, no farther from this snapshot's than the
    /// margin it was taken with (the bins are shared; no quad moves): the hits are those of
    /// a snapshot taken there, for the cost of updating each plane's distances.
    Snapshot seen_from(const Eigen::Vector3d& viewpoint) const;

   private:
    friend class Scene;
    struct Plane {
      Eigen::Vector3d axis_u, axis_v, normal;
      double size_u, size_v, inverse_texel;
      double distance;     ///< (origin - viewpoint) . normal
      double nearest;      ///< distance from the viewpoint to the rectangle
      double viewpoint_u;  ///< (viewpoint - origin) . axis_u
      double viewpoint_v;  ///< (viewpoint - origin) . axis_v
      const Texture* texture;
      float gain, offset;
      bool one_sided;  ///< hidden where distance >= 0 (seen from behind)
    };
    /// Whether viewpoint + t * direction (in front) lies on p's rectangle, and where (a, b).
    bool lands_inside(const Plane& p, const Eigen::Vector3d& direction, double t, double* a,
                      double* b) const;
    /// The bin of a direction: a cube map of kBinSide x kBinSide cells per face.
    static int bin_of(const Eigen::Vector3d& direction);
    /// Lists per bin of the planes a ray in that bin may hit (every plane whose bounding cone
    /// from the viewpoint comes within the bin's), nearest first; empty for few planes.
    void build_bins(const std::vector<double>& radii, const std::vector<Eigen::Vector3d>& centres);
    static constexpr int kBinSide = 8;
    /// Nearest first; `nearest` is a lower bound (by the margin, or by how far seen_from
    /// moved the viewpoint) that keeps that order.
    std::vector<Plane> planes_;
    Eigen::Vector3d box_min_, box_max_, viewpoint_;  ///< bounds of all planes
    double margin_ = 0.0;
    std::shared_ptr<const std::vector<std::vector<int>>> bins_;
  };
  /// `accelerate`: also sort the planes into bins by the directions they may be seen in
  /// (the same hits, fewer planes tried per ray; worth its cost for a whole frame or a block
  /// of rolling-shutter rows, not for one row). `margin`: the snapshot also serves viewpoints
  /// within this distance, through seen_from (a rolling shutter's rows).
  Snapshot snapshot(double time, const Eigen::Vector3d& viewpoint, bool accelerate = true,
                    double margin = 0.0) const;
};

}  // namespace cubemap_slam::synth
