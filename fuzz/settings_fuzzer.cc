// The settings file (docs/settings.md).
#include "cubemap_slam/settings.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  cubemap_fuzz::expect_parse_or_reject(
      [&] { (void)cubemap_slam::parse_settings(cubemap_fuzz::as_text(data, size), "fuzz"); });
  return 0;
}
