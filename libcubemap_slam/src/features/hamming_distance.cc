#include "cubemap_slam/features/orb_extractor.h"

#include <cstdint>
#include <cstring>

namespace cubemap_slam {
namespace {

// Bits set in a 64-bit word without the popcnt instruction (the build targets plain x86-64,
// where __builtin_popcountll becomes a libgcc call): the classic SWAR reduction.
inline int bit_count(uint64_t x) {
  x = x - ((x >> 1) & 0x5555555555555555ull);
  x = (x & 0x3333333333333333ull) + ((x >> 2) & 0x3333333333333333ull);
  x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0full;
  return static_cast<int>((x * 0x0101010101010101ull) >> 56);
}

}  // namespace

int hamming_distance(const uint8_t* a, const uint8_t* b) {
  int distance = 0;
  for (int i = 0; i < kOrbDescriptorBytes; i += 8) {
    uint64_t x, y;
    std::memcpy(&x, a + i, 8);
    std::memcpy(&y, b + i, 8);
    distance += bit_count(x ^ y);
  }
  return distance;
}

}  // namespace cubemap_slam
