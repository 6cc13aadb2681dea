#include "cubemap_slam/io/image_header.h"

#include <cctype>
#include <cstring>

namespace cubemap_slam {
namespace {

using Bytes = std::vector<unsigned char>;

bool has(const Bytes& b, size_t offset, size_t count) {
  return offset <= b.size() && count <= b.size() - offset;
}

std::uint64_t big_endian(const Bytes& b, size_t offset, int count) {
  std::uint64_t value = 0;
  for (int i = 0; i < count; ++i) value = (value << 8) | b[offset + i];
  return value;
}

std::uint64_t little_endian(const Bytes& b, size_t offset, int count) {
  std::uint64_t value = 0;
  for (int i = count - 1; i >= 0; --i) value = (value << 8) | b[offset + i];
  return value;
}

bool starts_with(const Bytes& b, const char* prefix, size_t count, size_t at = 0) {
  return has(b, at, count) && std::memcmp(b.data() + at, prefix, count) == 0;
}

std::optional<DeclaredImageSize> png_size(const Bytes& b) {
  // Signature (8 bytes), then the IHDR chunk: length (4), "IHDR", width (4), height (4).
  if (!starts_with(b, "IHDR", 4, 12) || !has(b, 16, 8)) return std::nullopt;
  return DeclaredImageSize{big_endian(b, 16, 4), big_endian(b, 20, 4)};
}

bool is_start_of_frame(unsigned char marker) {
  return marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
}

std::optional<DeclaredImageSize> jpeg_size(const Bytes& b) {
  size_t at = 2;  // after SOI
  while (has(b, at, 2)) {
    if (b[at] != 0xFF) {  // stray bytes before a marker, which the decoder skips too
      ++at;
      continue;
    }
    const unsigned char marker = b[at + 1];
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD8)) {  // no length field
      at += 2;
      continue;
    }
    if (marker == 0xD9 || marker == 0xDA || !has(b, at + 2, 2)) return std::nullopt;
    const size_t length = big_endian(b, at + 2, 2);
    if (is_start_of_frame(marker)) {
      // Length (2), sample precision (1), number of lines (2), samples per line (2).
      if (length < 7 || !has(b, at + 4, 5)) return std::nullopt;
      return DeclaredImageSize{big_endian(b, at + 7, 2), big_endian(b, at + 5, 2)};
    }
    if (length < 2) return std::nullopt;
    at += 2 + length;
  }
  return std::nullopt;
}

std::optional<DeclaredImageSize> bmp_size(const Bytes& b) {
  if (!has(b, 14, 4)) return std::nullopt;
  const std::uint64_t header_size = little_endian(b, 14, 4);
  if (header_size == 12 && has(b, 18, 4))  // BITMAPCOREHEADER: 16-bit width and height
    return DeclaredImageSize{little_endian(b, 18, 2), little_endian(b, 20, 2)};
  if (header_size < 36 || !has(b, 18, 8)) return std::nullopt;
  const auto width = static_cast<std::int32_t>(little_endian(b, 18, 4));
  const auto height = static_cast<std::int32_t>(little_endian(b, 22, 4));  // < 0: top-down
  const auto magnitude = [](std::int32_t v) {
    return v < 0 ? std::uint64_t{0} - static_cast<std::uint64_t>(static_cast<std::int64_t>(v))
                 : static_cast<std::uint64_t>(v);
  };
  return DeclaredImageSize{magnitude(width), magnitude(height)};
}

std::optional<DeclaredImageSize> pnm_size(const Bytes& b) {
  // "P5", then width and height as decimal numbers, each ended by one byte, between whitespace
  // and '#' comments.
  size_t at = 2;
  std::uint64_t numbers[2] = {0, 0};
  for (std::uint64_t& number : numbers) {
    while (at < b.size() && (std::isspace(b[at]) || b[at] == '#')) {
      if (b[at] == '#')
        while (at < b.size() && b[at] != '\n' && b[at] != '\r') ++at;
      else
        ++at;
    }
    if (at >= b.size() || !std::isdigit(b[at])) return std::nullopt;
    for (int digits = 0; at < b.size() && std::isdigit(b[at]); ++at, ++digits) {
      if (digits == 12) return std::nullopt;
      number = number * 10 + (b[at] - '0');
    }
    ++at;  // the byte that ends a number is skipped, whatever it is, as OpenCV's reader does
  }
  return DeclaredImageSize{numbers[0], numbers[1]};
}

std::optional<DeclaredImageSize> tiff_size(const Bytes& b) {
  const bool little = b[0] == 'I';
  const auto read = [&](size_t offset, int count) {
    return little ? little_endian(b, offset, count) : big_endian(b, offset, count);
  };
  if (!has(b, 4, 4)) return std::nullopt;
  const std::uint64_t ifd = read(4, 4);
  if (!has(b, ifd, 2)) return std::nullopt;
  const std::uint64_t entries = read(ifd, 2);
  std::optional<std::uint64_t> width, height;
  for (std::uint64_t i = 0; i < entries; ++i) {
    const size_t entry = ifd + 2 + 12 * i;
    if (!has(b, entry, 12)) return std::nullopt;
    const std::uint64_t tag = read(entry, 2);
    const std::uint64_t type = read(entry + 2, 2);
    if (tag != 256 && tag != 257) continue;           // ImageWidth, ImageLength
    if (type != 3 && type != 4) return std::nullopt;  // SHORT or LONG
    (tag == 256 ? width : height) = read(entry + 8, type == 3 ? 2 : 4);
  }
  if (!width || !height) return std::nullopt;
  return DeclaredImageSize{*width, *height};
}

std::optional<DeclaredImageSize> webp_size(const Bytes& b) {
  if (starts_with(b, "VP8X", 4, 12) && has(b, 24, 6))  // canvas size minus one, 24 bits each
    return DeclaredImageSize{little_endian(b, 24, 3) + 1, little_endian(b, 27, 3) + 1};
  if (starts_with(b, "VP8L", 4, 12) && has(b, 20, 5) && b[20] == 0x2F) {
    const std::uint64_t bits = little_endian(b, 21, 4);  // 14 bits each, minus one
    return DeclaredImageSize{(bits & 0x3FFF) + 1, ((bits >> 14) & 0x3FFF) + 1};
  }
  if (starts_with(b, "VP8 ", 4, 12) && has(b, 23, 7) && b[23] == 0x9D && b[24] == 0x01 &&
      b[25] == 0x2A)  // key frame start code, then 14-bit width and height
    return DeclaredImageSize{little_endian(b, 26, 2) & 0x3FFF, little_endian(b, 28, 2) & 0x3FFF};
  return std::nullopt;
}

}  // namespace

std::optional<ImageFormat> image_format(const Bytes& b) {
  if (starts_with(b, "\x89PNG\r\n\x1A\n", 8)) return ImageFormat::kPng;
  if (starts_with(b, "\xFF\xD8\xFF", 3)) return ImageFormat::kJpeg;
  if (starts_with(b, "II\x2A\x00", 4) || starts_with(b, "MM\x00\x2A", 4)) return ImageFormat::kTiff;
  if (starts_with(b, "BM", 2)) return ImageFormat::kBmp;
  if (has(b, 0, 3) && b[0] == 'P' && b[1] >= '1' && b[1] <= '6' && std::isspace(b[2]))
    return ImageFormat::kPnm;
  if (starts_with(b, "RIFF", 4) && starts_with(b, "WEBP", 4, 8)) return ImageFormat::kWebp;
  return std::nullopt;
}

std::optional<DeclaredImageSize> declared_image_size(const Bytes& b, ImageFormat format) {
  switch (format) {
    case ImageFormat::kPng:
      return png_size(b);
    case ImageFormat::kJpeg:
      return jpeg_size(b);
    case ImageFormat::kTiff:
      return tiff_size(b);
    case ImageFormat::kBmp:
      return bmp_size(b);
    case ImageFormat::kPnm:
      return pnm_size(b);
    case ImageFormat::kWebp:
      return webp_size(b);
  }
  return std::nullopt;
}

std::optional<DeclaredImageSize> declared_image_size(const Bytes& b) {
  const auto format = image_format(b);
  if (!format) return std::nullopt;
  return declared_image_size(b, *format);
}

}  // namespace cubemap_slam
