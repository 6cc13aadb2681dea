#pragma once

#include <opencv2/core.hpp>
#include <random>
#include <string>
#include <vector>

namespace cubemap_slam::synth {

/// A gray texture with its mip pyramid (CV_32F, values 0..255), repeating in both directions.
class Texture {
 public:
  explicit Texture(const cv::Mat& gray);

  /// Trilinear sample at texel coordinates (u, v) of level 0 with `footprint` texels per
  /// sample (chooses the mip level, so that no detail finer than the sample is aliased).
  float sample(double u, double v, double footprint) const;
  int width() const { return levels_[0].cols; }
  int height() const { return levels_[0].rows; }

 private:
  float bilinear(int level, double u, double v) const;
  std::vector<cv::Mat> levels_;
};

/// Textures for the synthetic scenes: real photographs where a Debian package installed
/// them (mate-backgrounds: /usr/share/backgrounds/mate/nature), otherwise, and in addition,
/// procedural ones (noise octaves with random shapes: corners at every scale). Deterministic
/// for a seed and the files present. At least `count` textures.
std::vector<Texture> load_scene_textures(int count, unsigned seed, bool use_photographs = true);

/// The folders searched for photographs.
std::vector<std::string> photograph_folders();

/// The folders of the random sequences' texture pool: every photograph Debian's wallpaper
/// packages put under /usr/share/backgrounds (mate-, gnome-, ukui-, sway-, lomiri-...) and
/// /usr/share/desktop-base. Never /usr/share/wallpapers: plasma-workspace-wallpapers' photographs
/// trained the default vocabulary.
std::vector<std::string> texture_pool_folders();

/// Every .jpg / .jpeg / .png under those folders (recursively), sorted.
std::vector<std::string> texture_pool_files();

/// `count` textures for a random scene, each a random crop (a quarter to all of the picture)
/// of a random photograph of `files`, turned by a multiple of 90 degrees, perhaps mirrored,
/// with a random contrast and brightness; photographs with few corners (soft close-ups,
/// flat artwork) are passed over. Procedural textures fill up what the files cannot give.
/// Deterministic for the generator's state and the files. `procedural_side`: the size of the
/// procedural ones (small ones make quick tests; they draw the same numbers).
std::vector<Texture> random_scene_textures(const std::vector<std::string>& files, int count,
                                           std::mt19937& rng, int procedural_side = 1024);

/// A procedural texture of size x size texels.
cv::Mat procedural_texture(int size, unsigned seed);

}  // namespace cubemap_slam::synth
