#pragma once

#include <opencv2/core.hpp>
#include <stdexcept>
#include <string>
#include <vector>

namespace cubemap_slam {

/// A frame decoded from a file and made 8-bit gray, with what the file held.
struct GrayImage {
  cv::Mat image;       ///< CV_8UC1
  std::string format;  ///< "8-bit gray", "8-bit colour", "16-bit gray", ...
};

/// An image file that cannot be used: what() is "path: reason".
class ImageFileError : public std::runtime_error {
 public:
  ImageFileError(const std::string& path, const std::string& reason)
      : std::runtime_error(path + ": " + reason), reason_(reason) {}
  const std::string& reason() const { return reason_; }

 private:
  std::string reason_;
};

/// The largest frame read: files declaring more (a side over 32768 pixels, or over 2^26
/// pixels, 8192 x 8192) are refused from their header, before the decoder allocates for them.
inline constexpr unsigned long long kMaxFrameSide = 32768;
inline constexpr unsigned long long kMaxFramePixels = 1ull << 26;

/// Reads an image file as 8-bit gray: colour (BGR or BGRA) becomes its luminance, 16 bits
/// are scaled to 8. PNG, JPEG, TIFF, BMP, PNM and WebP files only (told by their first
/// bytes; OpenCV's other decoders are not for frames, and some abort on a malformed file).
/// Throws ImageFileError when the file is missing, empty, of another format, cut short, larger
/// than kMaxFramePixels, not decodable, or of an unsupported pixel type.
GrayImage read_gray_image(const std::string& path);
/// The same for a file's bytes already read; `name` is the file errors name.
GrayImage decode_gray_image(const std::vector<uchar>& bytes, const std::string& name);
/// An image already decoded (a file's, a video's frame) made 8-bit gray the same way; throws
/// ImageFileError naming `name` for an unsupported pixel type.
GrayImage gray_image_of(const cv::Mat& decoded, const std::string& name);

}  // namespace cubemap_slam
