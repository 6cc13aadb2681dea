// calib_results.txt (OCamCalib), parsed.
#include <sstream>

#include "cubemap/ocam_io.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  cubemap_fuzz::expect_parse_or_reject([&] {
    std::istringstream in(cubemap_fuzz::as_text(data, size));
    (void)cubemap::parse_ocam_calib_txt(in, "fuzz");
  });
  return 0;
}
