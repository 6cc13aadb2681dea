#include "image_files.h"

#include "cubemap_slam/io/atomic_file.h"

#include <algorithm>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>

namespace cubemap_cli {
namespace fs = std::filesystem;

namespace {

bool has_image_extension(const fs::path& path) {
  static const std::set<std::string> kExtensions = {".png", ".jpg",  ".jpeg", ".bmp",
                                                    ".tif", ".tiff", ".pgm",  ".ppm"};
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
  return kExtensions.count(ext) > 0;
}

}  // namespace

std::vector<fs::path> collect_image_files(const std::vector<std::string>& inputs) {
  std::vector<fs::path> files;
  for (const std::string& input : inputs) {
    const fs::path path(input);
    std::error_code error;
    if (fs::is_directory(path, error)) {
      std::vector<fs::path> found;
      for (const auto& entry : fs::directory_iterator(path)) {
        if (entry.is_regular_file() && has_image_extension(entry.path())) {
          found.push_back(entry.path());
        }
      }
      std::sort(found.begin(), found.end());
      if (found.empty()) throw std::runtime_error(input + ": the folder holds no images");
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::exists(path, error)) {
      files.push_back(path);
    } else {
      throw std::runtime_error(input + ": no such file or folder");
    }
  }
  return files;
}

cv::Mat read_image(const fs::path& path) {
  cv::Mat image = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  if (image.empty()) throw std::runtime_error(path.string() + ": cannot read the image");
  if (image.depth() != CV_8U) {
    throw std::runtime_error(path.string() + ": only 8-bit images are supported");
  }
  if (image.channels() == 4) {
    cv::Mat bgr;
    cv::cvtColor(image, bgr, cv::COLOR_BGRA2BGR);
    return bgr;
  }
  if (image.channels() != 1 && image.channels() != 3) {
    throw std::runtime_error(path.string() + ": unsupported number of channels");
  }
  return image;
}

void write_image_atomically(const fs::path& path, const cv::Mat& image) {
  std::vector<uchar> bytes;
  const std::string ext = path.extension().string();
  if (!cv::imencode(ext.empty() ? ".png" : ext, image, bytes)) {
    throw std::runtime_error(path.string() + ": cannot encode the image");
  }
  cubemap_slam::write_file_atomically(
      path.string(), std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

void ensure_directory(const fs::path& dir) {
  std::error_code error;
  fs::create_directories(dir, error);
  if (error || !fs::is_directory(dir)) {
    throw std::runtime_error(dir.string() + ": cannot create the output folder");
  }
}

}  // namespace cubemap_cli
