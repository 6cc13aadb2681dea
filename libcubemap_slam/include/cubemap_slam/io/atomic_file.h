#pragma once

#include <string>
#include <string_view>

namespace cubemap_slam {

/// Writes `contents` (text or binary) to `path` so that the file is either the old one or the
/// complete new one: written beside it as "<path>.partial", then renamed (a process killed
/// meanwhile leaves at most the .partial file). Throws std::runtime_error "<path>: cannot
/// write the file (<reason>)" when it cannot (a full disk, a file-size limit), and the old
/// file stays as it was.
void write_file_atomically(const std::string& path, std::string_view contents);

}  // namespace cubemap_slam
