#pragma once

#include <optional>
#include <string>

namespace cubemap_test {

/// The shared reference data folder: $CUBEMAP_SHARED_DATA if set, else ../shared/data beside
/// the source tree. Empty when the folder does not exist (as in a user's clone).
std::optional<std::string> shared_data_dir();

/// Whether the data must be there: $CUBEMAP_SHARED_DATA is set (as CI sets it where the
/// folder exists), so a test that cannot find it fails instead of skipping.
bool shared_data_required();

}  // namespace cubemap_test

/// Binds `dir` to the shared data folder. Where it is absent the test skips, or fails when
/// $CUBEMAP_SHARED_DATA names it (a CI that has the folder but a test that could not read it).
#define CUBEMAP_REQUIRE_SHARED_DATA(dir)                                                           \
  const auto dir##_optional = ::cubemap_test::shared_data_dir();                                   \
  if (!dir##_optional && ::cubemap_test::shared_data_required())                                   \
    FAIL() << "CUBEMAP_SHARED_DATA is set but holds no calib/ folder";                             \
  if (!dir##_optional) GTEST_SKIP() << "shared reference data not found; set CUBEMAP_SHARED_DATA"; \
  const std::string dir = *dir##_optional
