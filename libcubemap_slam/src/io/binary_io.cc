#include "cubemap_slam/io/binary_io.h"

#include <fstream>

namespace cubemap_slam {

uint64_t fnv1a(const void* data, size_t size, uint64_t hash) {
  const auto* bytes = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < size; ++i) {
    hash ^= bytes[i];
    hash *= 1099511628211ull;
  }
  return hash;
}

std::string read_whole_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw cubemap::FileFormatError(path, 0, "cannot open the " + what);
  const std::streamoff size = in.tellg();
  std::string bytes(size > 0 ? static_cast<size_t>(size) : 0, '\0');
  in.seekg(0);
  if (size < 0 || !in.read(bytes.data(), size))
    throw cubemap::FileFormatError(path, 0, "cannot read the " + what);
  return bytes;
}

std::string BinaryReader::get_string(const char* what, size_t max_size) {
  const size_t at = at_;
  const uint32_t size = get<uint32_t>(what);
  if (size > max_size)
    fail_at(at, std::string(what) + ": length " + std::to_string(size) + " is out of range");
  std::string text(size, '\0');
  get_bytes(text.data(), size, what);
  return text;
}

size_t BinaryReader::get_count(const char* what, size_t min_record_bytes) {
  const size_t at = at_;
  const uint32_t count = get<uint32_t>(what);
  if (min_record_bytes > 0 && count > remaining() / min_record_bytes)
    fail_at(at, std::string(what) + " " + std::to_string(count) + " is more than the file holds");
  return count;
}

void BinaryReader::fail_at(size_t at, const std::string& problem) const {
  throw cubemap::FileFormatError(name_, 0, "at byte " + std::to_string(at) + ": " + problem);
}

}  // namespace cubemap_slam
