// The flat YAML camera of CubemapSLAM / MultiCol-SLAM, parsed.
#include "cubemap/ocam_io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  cubemap_fuzz::expect_parse_or_reject(
      [&] { (void)cubemap::parse_cubemapslam_yaml(cubemap_fuzz::as_text(data, size), "fuzz"); });
  return 0;
}
