#pragma once
// encodeSrgb8 for the CPU's bulk work (PNG rows, mip levels): the same count of thresholds,
// found from a lower bound looked up by the float's top 16 bits (a bucket spans at most two
// thresholds) instead of eight search steps. Equal to encodeSrgb8 for every float (ColourTest).
#include <bit>
#include <cstdint>

#include "deepimage/Srgb.h"

namespace deepimage {

namespace detail {
// lowest[b]: the code of the least positive float whose top 16 bits are b (below 1.0).
struct SrgbBuckets {
  uint8_t lowest[0x3f80];
  SrgbBuckets() {
    for (uint32_t b = 0; b < 0x3f80; ++b)
      lowest[b] = uint8_t(encodeSrgb8(std::bit_cast<float>(b << 16)));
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
  uint32_t code = detail::srgbBuckets().lowest[bits >> 16];
  while (code < 255 && x >= kSrgbThreshold[code + 1]) ++code;
  return code;
}

}  // namespace deepimage
