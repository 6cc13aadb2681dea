#include "cubemap_slam/io/gray_image.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "cubemap_slam/io/image_header.h"

namespace cubemap_slam {
namespace {

// Whether `marker` occurs within the last `window` bytes.
bool ends_near(const std::vector<uchar>& bytes, std::initializer_list<uchar> marker,
               size_t window) {
  const auto from = bytes.end() - static_cast<std::ptrdiff_t>(std::min(window, bytes.size()));
  return std::search(from, bytes.end(), marker.begin(), marker.end()) != bytes.end();
}

// Whether OpenCV's DICOM (GDCM) or GDAL decoder would claim the bytes: they look for "DICM"
// at offset 128 and "DTED" at 140, and imdecode hands the bytes to them when the decoder of
// the format the first bytes name declines (a damaged WebP header, say). GDCM aborts on a
// malformed file; GDAL reads hundreds of formats from a temporary file and prints its errors.
bool claimed_by_a_non_frame_decoder(const std::vector<uchar>& bytes) {
  const auto holds = [&](size_t at, const char* tag) {
    return bytes.size() >= at + 4 && std::equal(tag, tag + 4, bytes.begin() + at);
  };
  return holds(128, "DICM") || holds(140, "DTED");
}

// A PNG or JPEG file cut short (a copy or a recording interrupted): the decoders would
// print their own complaints, and a JPEG decoder fills the missing rows with gray.
bool cut_short(const std::vector<uchar>& bytes, ImageFormat format) {
  if (format == ImageFormat::kPng) return !ends_near(bytes, {'I', 'E', 'N', 'D'}, 16);
  if (format == ImageFormat::kJpeg) return !ends_near(bytes, {0xFF, 0xD9}, 64);
  return false;
}

}  // namespace

GrayImage read_gray_image(const std::string& path) {
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error))
    throw ImageFileError(path, "no such image file");
  std::ifstream in(path, std::ios::binary);
  const std::vector<uchar> bytes((std::istreambuf_iterator<char>(in)),
                                 std::istreambuf_iterator<char>());
  if (!in.eof() && in.fail()) throw ImageFileError(path, "cannot read the file");
  return decode_gray_image(bytes, path);
}

GrayImage decode_gray_image(const std::vector<uchar>& bytes, const std::string& path) {
  if (bytes.empty()) throw ImageFileError(path, "the file is empty");
  // Only the formats of frames: OpenCV would also try its other decoders (DICOM, JPEG 2000,
  // OpenEXR, ...), some of which abort the process or print to the terminal on a malformed file.
  const auto format = image_format(bytes);
  if (!format || claimed_by_a_non_frame_decoder(bytes))
    throw ImageFileError(path, "not a PNG, JPEG, TIFF, BMP, PNM or WebP image");
  if (cut_short(bytes, *format)) throw ImageFileError(path, "the file is cut short");
  // The decoders allocate what the header declares: too large a frame is refused first, and so
  // is a header that gives no size (a decoder may read one where this does not).
  const auto size = declared_image_size(bytes, *format);
  if (!size) throw ImageFileError(path, "the header gives no image size");
  if (size->width == 0 || size->height == 0)
    throw ImageFileError(path, "the header declares an empty image");
  if (size->width > kMaxFrameSide || size->height > kMaxFrameSide ||
      size->width * size->height > kMaxFramePixels)
    throw ImageFileError(path, "the header declares " + std::to_string(size->width) + " x " +
                                   std::to_string(size->height) +
                                   " pixels, more than any camera's frame");
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception&) {
    decoded.release();
  }
  if (decoded.empty())
    throw ImageFileError(path, "not an image OpenCV can decode, or cut short");
  return gray_image_of(decoded, path);
}

GrayImage gray_image_of(const cv::Mat& decoded, const std::string& path) {
  const int channels = decoded.channels();
  const int depth = decoded.depth();
  if (depth != CV_8U && depth != CV_16U)
    throw ImageFileError(path, "unsupported pixel type (8- or 16-bit integers only)");
  if (channels != 1 && channels != 3 && channels != 4)
    throw ImageFileError(path, std::to_string(channels) + " channels (1, 3 or 4 only)");
  GrayImage gray;
  gray.format = std::string(depth == CV_8U ? "8-bit " : "16-bit ") +
                (channels == 1 ? "gray" : channels == 3 ? "colour" : "colour with alpha");
  cv::Mat one_channel = decoded;
  if (channels != 1)
    cv::cvtColor(decoded, one_channel, channels == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
  if (depth == CV_16U)
    one_channel.convertTo(gray.image, CV_8U, 1.0 / 257.0);
  else
    gray.image = one_channel;
  return gray;
}

}  // namespace cubemap_slam
