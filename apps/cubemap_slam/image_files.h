#pragma once

#include <filesystem>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace cubemap_cli {

/// Image files named on the command line: files as given, folders expanded to their image
/// files (png, jpg, jpeg, bmp, tif, tiff, pgm, ppm) in name order. Throws std::runtime_error
/// for a path that does not exist.
std::vector<std::filesystem::path> collect_image_files(const std::vector<std::string>& inputs);

/// Reads an image as stored (gray stays gray, colour becomes BGR). Throws std::runtime_error
/// "<path>: cannot read the image" when it cannot be decoded.
cv::Mat read_image(const std::filesystem::path& path);

/// Writes an image so that `path` is either absent or complete: encoded in memory, then
/// cubemap_slam::write_file_atomically. Throws std::runtime_error on failure.
void write_image_atomically(const std::filesystem::path& path, const cv::Mat& image);

/// Creates the folder (and parents) if needed; throws when it cannot.
void ensure_directory(const std::filesystem::path& dir);

}  // namespace cubemap_cli
