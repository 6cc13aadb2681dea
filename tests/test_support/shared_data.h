#pragma once

#include <optional>
#include <string>

namespace cubemap_test {

/// The shared reference data folder: $CUBEMAP_SHARED_DATA if set, else ../shared/data beside
/// the source tree. Empty when the folder does not exist (as in a user's clone).
std::optional<std::string> shared_data_dir();

}  // namespace cubemap_test

/// Binds `dir` to the shared data folder or skips the test when it is absent.
#define CUBEMAP_REQUIRE_SHARED_DATA(dir)                                                           \
  const auto dir##_optional = ::cubemap_test::shared_data_dir();                                   \
  if (!dir##_optional) GTEST_SKIP() << "shared reference data not found; set CUBEMAP_SHARED_DATA"; \
  const std::string dir = *dir##_optional
