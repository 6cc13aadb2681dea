#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace cubemap_slam {

/// The image formats read as frames.
enum class ImageFormat { kPng, kJpeg, kTiff, kBmp, kPnm, kWebp };

/// The format the first bytes name, told as OpenCV's own decoders tell it (the whole 8-byte PNG
/// signature, FF D8 FF for JPEG, "II*\0" or "MM\0*" for TIFF, "BM", "P1"-"P6" and a whitespace
/// byte, "RIFF" and "WEBP" at 8); nullopt for any other bytes.
std::optional<ImageFormat> image_format(const std::vector<unsigned char>& bytes);

/// The width and height an image file declares, in pixels.
struct DeclaredImageSize {
  std::uint64_t width = 0;
  std::uint64_t height = 0;
};

/// The size declared in the header of a PNG (IHDR), JPEG (the first SOFn segment), BMP, PNM
/// (P1-P6), TIFF (the first IFD) or WebP (VP8, VP8L or VP8X) file, read without decoding it.
/// nullopt when image_format() does not name one of these, or the header is not where and as the
/// format puts it (such a file is not decodable; decode_gray_image refuses it).
std::optional<DeclaredImageSize> declared_image_size(const std::vector<unsigned char>& bytes);
/// The same for bytes whose format is already told.
std::optional<DeclaredImageSize> declared_image_size(const std::vector<unsigned char>& bytes,
                                                     ImageFormat format);

}  // namespace cubemap_slam
