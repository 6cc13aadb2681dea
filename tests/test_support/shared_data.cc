#include "test_support/shared_data.h"

#include <cstdlib>
#include <filesystem>

namespace cubemap_test {

std::optional<std::string> shared_data_dir() {
  const char* env = std::getenv("CUBEMAP_SHARED_DATA");
  const std::string dir = env && *env ? env : CUBEMAP_DEFAULT_SHARED_DATA;
  if (!std::filesystem::is_directory(std::filesystem::path(dir) / "calib")) return std::nullopt;
  return dir;
}

bool shared_data_required() {
  const char* env = std::getenv("CUBEMAP_SHARED_DATA");
  return env && *env;
}

}  // namespace cubemap_test
