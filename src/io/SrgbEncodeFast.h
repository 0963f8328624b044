#pragma once
// encodeSrgb8 for bulk work (PNG rows, mip levels, the SIMD span shader): the same count of
// thresholds, from the code of the float's 16-bit bucket (looked up) and the one threshold a
// bucket can hold above it, instead of eight search steps. Equal to encodeSrgb8 for every float
// (ColourTest).
#include <bit>
#include <cstdint>
#include <limits>

#include "deepimage/Srgb.h"

namespace deepimage {

namespace detail {
// lowest[b]: the code of the least positive float whose top 16 bits are b (below 1.0), padded
// so that a SIMD gather may read a 32-bit word at any b; threshold: kSrgbThreshold with +inf
// at 256, so the one test above code 255 never passes.
struct SrgbBuckets {
  uint8_t lowest[0x3f80 + 4] = {};
  float threshold[257];
  SrgbBuckets() {
    for (uint32_t b = 0; b < 0x3f80; ++b)
      lowest[b] = uint8_t(encodeSrgb8(std::bit_cast<float>(b << 16)));
    for (int k = 0; k < 256; ++k) threshold[k] = kSrgbThreshold[k];
    threshold[256] = std::numeric_limits<float>::infinity();
  }
};
inline const SrgbBuckets& srgbBuckets() {
  static const SrgbBuckets buckets;
  return buckets;
}
}  // namespace detail

inline uint32_t encodeSrgb8Fast(float x) {
  const uint32_t bits = std::bit_cast<uint32_t>(x);
  // 1.0 and above give 255; negatives (sign bit), -0 and NaN give 0.
  if (bits >= 0x3f800000u) return x >= 1.0f ? 255u : 0u;
  const detail::SrgbBuckets& b = detail::srgbBuckets();
  const uint32_t code = b.lowest[bits >> 16];
  return code + (x >= b.threshold[code + 1]);  // a bucket holds at most one threshold
}

}  // namespace deepimage
