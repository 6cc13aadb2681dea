// The project's binary map file (run --save-map). Each input is read as it is, and once more
// with its last 8 bytes set to the right checksum, so that the fuzzer gets past the checksum
// into the records and the links between them.
#include <cstring>

#include "cubemap_slam/io/binary_io.h"
#include "cubemap_slam/io/map_file.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::string bytes = cubemap_fuzz::as_text(data, size);
  cubemap_fuzz::expect_parse_or_reject([&] { (void)cubemap_slam::parse_map(bytes, "fuzz"); });
  if (bytes.size() >= 8) {
    const uint64_t sum = cubemap_slam::fnv1a(bytes.data(), bytes.size() - 8);
    std::memcpy(bytes.data() + bytes.size() - 8, &sum, sizeof(sum));
    cubemap_fuzz::expect_parse_or_reject([&] { (void)cubemap_slam::parse_map(bytes, "fuzz"); });
  }
  return 0;
}
