#include "vocab_command.h"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "camera_loading.h"
#include "cubemap_slam/place/training_descriptors.h"
#include "cubemap_slam/place/vocabulary.h"
#include "cubemap_slam/place/vocabulary_io.h"
#include "cubemap_slam/settings.h"
#include "frame_source.h"
#include "progress.h"

namespace cubemap_cli {
namespace fs = std::filesystem;
using namespace cubemap_slam;

namespace {

struct VocabOptions {
  std::vector<std::string> datasets, image_folders, photo_folders;
  std::string calib, settings, out, text_out;
  int every = 5;
  int max_side = 1600;
  int photo_features = 3000;
  VocabularyTrainingOptions training;
};

bool is_image_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" ||
         ext == ".tiff" || ext == ".pgm" || ext == ".webp";
}

/// Image files under `folder`, recursively, in path order (for a reproducible vocabulary);
/// symbolic links (other names of the same picture) and empty files are left out.
std::vector<fs::path> photographs_under(const std::string& folder) {
  if (!fs::is_directory(folder)) throw std::runtime_error(folder + ": not a folder");
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(folder))
    if (!e.is_symlink() && e.is_regular_file() && e.file_size() > 0 && is_image_file(e.path()))
      files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

/// Descriptors of every `every`-th frame of a fisheye sequence, through the rig and the
/// face extractor of `run`.
void add_sequence(FrameSource& source, const Settings& settings, int every, const std::string& name,
                  std::vector<std::vector<OrbDescriptor>>* images) {
  const cubemap::CameraModel camera = source.camera();
  const Rig rig = make_rig(settings, camera);
  const OrbExtractor extractor(rig, settings.orb);
  RigImages faces;
  Progress progress("vocab: " + name, source.size());
  for (size_t i = 0; i < source.size(); i += static_cast<size_t>(every)) {
    cv::Mat image;
    try {
      image = source.load(i).image;
    } catch (const std::exception& e) {
      progress.finish();
      std::cerr << "vocab: warning: skipping frame " << i << ": " << e.what() << std::endl;
      continue;
    }
    rig.render(image, faces);
    images->push_back(descriptors_of(extractor.extract(faces)));
    progress.update(i + 1);
  }
  progress.finish();
}

void run_vocab(const VocabOptions& o) {
  o.training.validate();
  if (o.datasets.empty() && o.image_folders.empty() && o.photo_folders.empty())
    throw std::runtime_error("give at least one --dataset, --images or --photos");
  const Settings settings = o.settings.empty() ? Settings{} : read_settings(o.settings);
  std::vector<std::vector<OrbDescriptor>> images;
  for (const std::string& d : o.datasets) {
    auto source = open_dataset_source(d);
    add_sequence(*source, settings, o.every, d, &images);
  }
  for (const std::string& folder : o.image_folders) {
    const std::string calib = !o.calib.empty() ? o.calib : settings.camera_file;
    if (calib.empty()) throw std::runtime_error("--images needs --calib (or Camera.file)");
    const cubemap::CameraModel camera = load_camera_file(calib, settings.camera_fov_degrees);
    auto source = open_image_folder_source(folder, "", 30.0, camera);
    add_sequence(*source, settings, o.every, folder, &images);
  }
  for (const std::string& folder : o.photo_folders) {
    const std::vector<fs::path> files = photographs_under(folder);
    Progress progress("vocab: " + folder, files.size());
    for (size_t i = 0; i < files.size(); ++i) {
      const cv::Mat gray = cv::imread(files[i].string(), cv::IMREAD_GRAYSCALE);
      if (gray.empty()) {
        progress.finish();
        std::cerr << "vocab: warning: skipping " << files[i].string() << ": cannot decode"
                  << std::endl;
        continue;
      }
      OrbOptions orb = settings.orb;
      orb.num_features = o.photo_features;
      images.push_back(photograph_descriptors(gray, orb, o.max_side));
      progress.update(i + 1);
    }
    progress.finish();
  }
  size_t total = 0;
  for (const auto& image : images) total += image.size();
  if (total == 0) throw std::runtime_error("no descriptors found in the given images");
  std::cout << "vocab: " << total << " descriptors from " << images.size() << " images; k "
            << o.training.branching << ", L " << o.training.levels << ", seed " << o.training.seed
            << std::endl;
  size_t expected = 1, level = 1;
  for (int l = 0; l < o.training.levels - 1; ++l) expected += (level *= o.training.branching);
  Progress progress("vocab: clustering", expected);
  const Vocabulary vocabulary = Vocabulary::train(images, o.training, [&](size_t done, size_t) {
    if (done % 64 == 0) progress.update(std::min(done, expected));
  });
  progress.finish();
  write_vocabulary(o.out, vocabulary);
  if (!o.text_out.empty()) write_dbow2_text(o.text_out, vocabulary);
  std::cout << "vocab: " << vocabulary.num_words() << " words, " << vocabulary.nodes().size()
            << " nodes, checksum " << std::hex << vocabulary.checksum() << std::dec << "; wrote "
            << o.out << (o.text_out.empty() ? "" : " and " + o.text_out) << std::endl;
}

}  // namespace

void add_vocab_command(CLI::App& app) {
  auto o = std::make_shared<VocabOptions>();
  CLI::App* cmd = app.add_subcommand("vocab", "Train an ORB vocabulary for place recognition");
  cmd->add_option("--dataset", o->datasets,
                  "Dataset folder (fisheye, through the rig); repeatable");
  cmd->add_option("--images", o->image_folders,
                  "Folder of fisheye frames (needs --calib); repeatable");
  cmd->add_option("--calib", o->calib, "Camera of --images: any calibration file (as run --calib)");
  cmd->add_option("--photos", o->photo_folders,
                  "Folder of ordinary photographs, searched recursively; repeatable");
  cmd->add_option("--settings", o->settings,
                  "Settings file: rig and ORB options (docs/settings.md)");
  cmd->add_option("--every", o->every, "Use every N-th frame of a sequence")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd->add_option("--max-side", o->max_side, "Photographs are scaled to this longer side at most")
      ->check(CLI::Range(64, 16384))
      ->capture_default_str();
  cmd->add_option("--photo-features", o->photo_features, "ORB features per photograph")
      ->check(CLI::Range(100, 100000))
      ->capture_default_str();
  cmd->add_option("--k", o->training.branching, "Branching factor")
      ->check(CLI::Range(2, 64))
      ->capture_default_str();
  cmd->add_option("--levels", o->training.levels, "Depth of the tree")
      ->check(CLI::Range(1, 10))
      ->capture_default_str();
  cmd->add_option("--seed", o->training.seed, "Seed of the k-means++ seeding")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "Output vocabulary (our binary format)")->required();
  cmd->add_option("--text-out", o->text_out, "Also write DBoW2's text format (ORBvoc.txt style)");
  cmd->footer(
      "The same inputs, options and seed give the same file, bit for bit. `run --vocab FILE` "
      "reads it, or a DBoW2 text vocabulary such as ORB-SLAM's ORBvoc.txt.");
  cmd->callback([o]() { run_vocab(*o); });
}

}  // namespace cubemap_cli
