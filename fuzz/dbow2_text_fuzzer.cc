// A DBoW2 text vocabulary (ORBvoc.txt).
#include "cubemap_slam/place/vocabulary_io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  cubemap_fuzz::expect_parse_or_reject(
      [&] { (void)cubemap_slam::parse_dbow2_text(cubemap_fuzz::as_text(data, size), "fuzz"); });
  return 0;
}
