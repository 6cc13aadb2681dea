// A dataset's images.txt.
#include <sstream>

#include "cubemap_slam/io/dataset.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  cubemap_fuzz::expect_parse_or_reject([&] {
    std::istringstream in(cubemap_fuzz::as_text(data, size));
    (void)cubemap_slam::parse_image_list(in, "fuzz");
  });
  return 0;
}
