#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

#include "cubemap/file_format_error.h"

namespace cubemap_slam {

inline constexpr uint64_t kFnv1aStart = 14695981039346656037ull;
/// FNV-1a (64 bits) of `size` bytes, continuing from `hash` (the checksum of our binary
/// files and of a vocabulary).
uint64_t fnv1a(const void* data, size_t size, uint64_t hash = kFnv1aStart);

/// The whole of a file, read in one piece; cubemap::FileFormatError "<path>: cannot open the
/// <what>" (or "cannot read") when it cannot.
std::string read_whole_file(const std::string& path, const std::string& what);

/// Appends little-endian values to a byte string (the machine's order; we build for x86-64
/// and ARM64, both little-endian).
class BinaryWriter {
 public:
  template <typename T>
  void put(const T& value) {
    static_assert(std::is_arithmetic_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void put_bytes(const void* data, size_t size) {
    bytes_.append(static_cast<const char*>(data), size);
  }
  /// u32 length, then the bytes.
  void put_string(const std::string& text) {
    put<uint32_t>(static_cast<uint32_t>(text.size()));
    bytes_.append(text);
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

/// Reads values back from [begin, end) of a byte string, each read checked against the end:
/// a file cut short throws cubemap::FileFormatError "<name>: at byte B: truncated: <what>".
class BinaryReader {
 public:
  BinaryReader(const std::string& bytes, size_t begin, size_t end, std::string name)
      : bytes_(bytes), at_(begin), end_(end), name_(std::move(name)) {}

  template <typename T>
  T get(const char* what) {
    static_assert(std::is_arithmetic_v<T>);
    require(sizeof(T), what);
    T value;
    std::memcpy(&value, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return value;
  }
  void get_bytes(void* out, size_t size, const char* what) {
    require(size, what);
    std::memcpy(out, bytes_.data() + at_, size);
    at_ += size;
  }
  std::string get_string(const char* what, size_t max_size);
  /// A count of records of at least `min_record_bytes` each, checked against what is left
  /// (a damaged count cannot ask for more memory than the file could fill).
  size_t get_count(const char* what, size_t min_record_bytes);
  /// Throws "<name>: at byte B: <problem>" at the current position (or at `at`).
  [[noreturn]] void fail(const std::string& problem) const { fail_at(at_, problem); }
  [[noreturn]] void fail_at(size_t at, const std::string& problem) const;
  size_t position() const { return at_; }
  size_t remaining() const { return end_ - at_; }

 private:
  void require(size_t size, const char* what) const {
    if (end_ - at_ < size) fail(std::string("truncated: expected ") + what);
  }
  const std::string& bytes_;
  size_t at_;
  size_t end_;
  std::string name_;
};

}  // namespace cubemap_slam
