#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace cubemap_slam {

/// The width and height an image file declares, in pixels.
struct DeclaredImageSize {
  std::uint64_t width = 0;
  std::uint64_t height = 0;
};

/// The size declared in the header of a PNG (IHDR), JPEG (the first SOFn segment), BMP, PNM
/// (P1-P6), TIFF (the first IFD) or WebP (VP8, VP8L or VP8X) file, read without decoding it.
/// nullopt when the bytes are of another format or the header is not where and as the format
/// puts it (such a file is not decodable; decode_gray_image refuses it).
std::optional<DeclaredImageSize> declared_image_size(const std::vector<unsigned char>& bytes);

}  // namespace cubemap_slam
