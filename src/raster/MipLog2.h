#pragma once
// log2 for choosing mip levels, written out so that the scalar shader and the SIMD span shader
// (SpanShader.cpp) compute it with the same operations and agree to the bit; libm's log2f
// cannot be matched that way. Exact at powers of two, within 1e-7 relative elsewhere: the
// mantissa m is moved into [sqrt(1/2), sqrt(2)) and ln m = 2 atanh(s), s = (m - 1) / (m + 1),
// as a series in s to the 9th power (|s| <= 0.172, so the first term left out is below 4e-10).
#include <bit>
#include <cstdint>

namespace deepimage::raster {

namespace mip_log2 {
inline constexpr float kC1 = 2.0f, kC3 = 2.0f / 3.0f, kC5 = 2.0f / 5.0f, kC7 = 2.0f / 7.0f,
                       kC9 = 2.0f / 9.0f;
inline constexpr float kInvLn2 = 1.44269504088896341f;
inline constexpr uint32_t kSqrt2Mantissa = 0x3504f3;  // mantissa bits of sqrt(2)
}  // namespace mip_log2

// For positive normal x (what the mip level asks of it); other inputs give finite nonsense
// that the caller's clamp absorbs.
inline float mipLog2(float x) {
  using namespace mip_log2;
  const uint32_t bits = std::bit_cast<uint32_t>(x);
  const uint32_t mantissa = bits & 0x7fffffu;
  // Mantissas above sqrt(2) take the next exponent and half the mantissa, so m < sqrt(2).
  const uint32_t up = mantissa > kSqrt2Mantissa ? 1u : 0u;
  const int32_t e = int32_t((bits >> 23) & 0xffu) - 127 + int32_t(up);
  const float m = std::bit_cast<float>(mantissa | ((127u - up) << 23));
  const float s = (m - 1.0f) / (m + 1.0f);
  const float s2 = s * s;
  const float p = (((kC9 * s2 + kC7) * s2 + kC5) * s2 + kC3) * s2 + kC1;
  return float(e) + (s * p) * kInvLn2;
}

}  // namespace deepimage::raster
