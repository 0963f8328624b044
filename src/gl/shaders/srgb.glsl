// Srgb.h's tables, uploaded from the C++ floats (bound at BINDING_SRGB_TABLES), and
// its encode and decode: the same comparisons and lookups, so GL's codes and linear values are
// the CPU's to the bit. std140 packs a float array four to a vec4.
#include "GlShared.h"

layout(std140, binding = BINDING_SRGB_TABLES) uniform SrgbTables {
  vec4 srgbDecode4[64];
  vec4 srgbThreshold4[64];
};

float decodeSrgb8(uint code) {
  code &= 0xffu;
  return srgbDecode4[code >> 2][code & 3u];
}

// encodeSrgb8: how many thresholds x reaches, by binary search (NaN gives 0).
uint encodeSrgb8(float x) {
  uint code = 0u;
  for (uint step = 128u; step > 0u; step >>= 1u) {
    uint probe = code + step;
    if (x >= srgbThreshold4[probe >> 2][probe & 3u]) code = probe;
  }
  return code;
}

// Straight linear colour to sRGB8_ALPHA8 (packSrgb8Alpha8) and back (unpackSrgb8Alpha8).
uint packSrgb8Alpha8(vec4 c) {
  precise float a = clamp(c.a, 0.0, 1.0) * 255.0 + 0.5;
  return encodeSrgb8(c.r) | (encodeSrgb8(c.g) << 8) | (encodeSrgb8(c.b) << 16) |
         (uint(a) << 24);
}

vec4 unpackSrgb8Alpha8(uint p) {
  precise float a = float(p >> 24) * (1.0 / 255.0);
  return vec4(decodeSrgb8(p), decodeSrgb8(p >> 8), decodeSrgb8(p >> 16), a);
}
