#pragma once
// The OIT fragment: 8 bytes, packed RGBA8 colour and a positive eye-space depth (thesis ch. 5:
// colour packed into 32 bits beside a 32-bit depth). The colour is straight (not premultiplied)
// with RGB sRGB-encoded and alpha linear, as GL's SRGB8_ALPHA8 stores it: 8 bits spent where the
// eye sees steps, and decoded to linear light for compositing (Srgb.h). Its 64-bit key puts the
// depth's bits in the high half: for positive floats the bit pattern orders like the value, and the
// colour in the low half breaks ties, so sorting by key is a total order that never depends on
// thread timing.
#include <bit>
#include <cstdint>
#include <glm/glm.hpp>

#include "deepimage/Srgb.h"

namespace deepimage {

struct Fragment {
  uint32_t rgba = 0;  // R in the low byte, A in the high byte (GL's packUnorm4x8 layout)
  float depth = 0.0f;

  uint64_t key() const { return (uint64_t(std::bit_cast<uint32_t>(depth)) << 32) | rgba; }
  static Fragment fromKey(uint64_t key) {
    return {uint32_t(key), std::bit_cast<float>(uint32_t(key >> 32))};
  }
  friend bool operator==(const Fragment&, const Fragment&) = default;
};
static_assert(sizeof(Fragment) == 8);
// Read as one 64-bit word, a Fragment is its key: LFB data can be sorted as keys in place.
static_assert(std::endian::native == std::endian::little, "Fragment layout assumes little endian");

inline uint64_t asKey(const Fragment& f) {
  uint64_t k;
  static_assert(sizeof k == sizeof f);
  __builtin_memcpy(&k, &f, sizeof k);
  return k;
}

// A fragment on its way from the rasterizer to a capture sink.
struct PixelFragment {
  uint32_t pixel;  // y * width + x, row 0 at the top of the image
  Fragment fragment;
};

// Four unorm8 codes as they are (c in 0..1 each): for colour already encoded, such as the
// normal and uv visualisations (their values are the sRGB codes shown) and tests' fragments.
inline uint32_t packRgba8(glm::vec4 c) {
  auto q = [](float v) { return uint32_t(glm::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f); };
  return q(c.r) | (q(c.g) << 8) | (q(c.b) << 16) | (q(c.a) << 24);
}

inline glm::vec4 unpackRgba8(uint32_t p) {
  constexpr float k = 1.0f / 255.0f;
  return {float(p & 0xff) * k, float((p >> 8) & 0xff) * k, float((p >> 16) & 0xff) * k,
          float(p >> 24) * k};
}

// Straight linear colour to a fragment's word: RGB sRGB-encoded (nearest code), alpha linear.
inline uint32_t packSrgb8Alpha8(glm::vec4 linear) {
  const uint32_t a = uint32_t(glm::clamp(linear.a, 0.0f, 1.0f) * 255.0f + 0.5f);
  return encodeSrgb8(linear.r) | (encodeSrgb8(linear.g) << 8) | (encodeSrgb8(linear.b) << 16) |
         (a << 24);
}

// A fragment's word as straight linear colour: the one decode of every resolve, CPU and GL.
inline glm::vec4 unpackSrgb8Alpha8(uint32_t p) {
  return {decodeSrgb8(p), decodeSrgb8(p >> 8), decodeSrgb8(p >> 16),
          float(p >> 24) * (1.0f / 255.0f)};
}

}  // namespace deepimage
