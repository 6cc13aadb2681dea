#include "cubemap_slam/io/atomic_file.h"

#include <filesystem>
#include <fstream>
#include <stdexcept>

namespace cubemap_slam {

void write_file_atomically(const std::string& path, std::string_view contents) {
  const std::string temporary = path + ".partial";
  std::error_code ignored;
  {
    std::ofstream out(temporary, std::ios::binary);
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    if (!out) {
      std::filesystem::remove(temporary, ignored);
      throw std::runtime_error(path + ": cannot write the file");
    }
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary, ignored);
    throw std::runtime_error(path + ": cannot write the file");
  }
}

}  // namespace cubemap_slam
