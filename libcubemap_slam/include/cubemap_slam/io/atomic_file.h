#pragma once

#include <string>
#include <string_view>

namespace cubemap_slam {

/// Writes `contents` (text or binary) to `path` so that the file is either the old one or the
/// complete new one: written beside it as "<path>.partial", then renamed. Throws
/// std::runtime_error "<path>: cannot write the file" when it cannot.
void write_file_atomically(const std::string& path, std::string_view contents);

}  // namespace cubemap_slam
