#pragma once
// What the fuzz targets share: the input as text, and the errors a parser may throw for bad
// input (anything else escaping is a finding, as is a crash or a sanitizer report).
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "cubemap/file_format_error.h"

namespace cubemap_fuzz {

inline std::string as_text(const uint8_t* data, size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// Runs `parse`; the documented rejections of bad input are swallowed.
template <typename Parse>
void expect_parse_or_reject(Parse&& parse) {
  try {
    parse();
  } catch (const cubemap::FileFormatError&) {
  } catch (const std::invalid_argument&) {
  }
}

}  // namespace cubemap_fuzz
