// A frame's file bytes (PNG, JPEG, ...) decoded as load_gray decodes them.
#include "cubemap_slam/io/gray_image.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    (void)cubemap_slam::decode_gray_image(std::vector<uchar>(data, data + size), "fuzz");
  } catch (const cubemap_slam::ImageFileError&) {
  }
  return 0;
}
