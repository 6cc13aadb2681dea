#include "cubemap_slam/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace cubemap_slam {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& temporary, int error) {
  std::error_code ignored;
  std::filesystem::remove(temporary, ignored);
  throw std::runtime_error(path + ": cannot write the file (" + std::strerror(error) + ")");
}

}  // namespace

void write_file_atomically(const std::string& path, std::string_view contents) {
  const std::string temporary = path + ".partial";
  // POSIX calls, not a stream: every short write and the close are checked, so a full disk
  // or a file-size limit is an error here, not a truncated file renamed into place.
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, temporary, errno);
  const char* data = contents.data();
  size_t left = contents.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : ENOSPC;
      ::close(fd);
      fail(path, temporary, error);
    }
    data += n;
    left -= static_cast<size_t>(n);
  }
  if (::close(fd) != 0) fail(path, temporary, errno);
  if (::rename(temporary.c_str(), path.c_str()) != 0) fail(path, temporary, errno);
}

}  // namespace cubemap_slam
