#pragma once
// A unit vector in 2x16-bit octahedral form (x in the low half; error < 0.0001 rad): how a
// geometry capture stores each fragment's eye-space normal in 4 bytes beside the 8-byte
// fragment. Inline, so the rasterizer (core) and deepimage_sampling share one definition.
#include <cmath>
#include <cstdint>
#include <glm/glm.hpp>

namespace deepimage {
namespace octahedral_detail {

inline glm::vec2 signNotZero(glm::vec2 v) {
  return {v.x >= 0.0f ? 1.0f : -1.0f, v.y >= 0.0f ? 1.0f : -1.0f};
}
inline uint32_t toSnorm16(float v) {
  return uint32_t(int32_t(std::lround(glm::clamp(v, -1.0f, 1.0f) * 32767.0f))) & 0xffffu;
}
inline float fromSnorm16(uint32_t bits) {
  return glm::max(float(int16_t(uint16_t(bits))) / 32767.0f, -1.0f);
}

}  // namespace octahedral_detail

// Project onto the octahedron |x| + |y| + |z| = 1, fold the lower half over the diagonals.
// A zero (or not finite) vector encodes as +z.
inline uint32_t encodeOctahedral(glm::vec3 n) {
  using namespace octahedral_detail;
  const float l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  if (!(l1 > 0.0f) || !std::isfinite(l1)) return 0;  // (0, 0) decodes as +z
  n /= l1;
  glm::vec2 p(n.x, n.y);
  if (n.z < 0.0f) p = (1.0f - glm::abs(glm::vec2(p.y, p.x))) * signNotZero(p);
  return toSnorm16(p.x) | (toSnorm16(p.y) << 16);
}

inline glm::vec3 decodeOctahedral(uint32_t packed) {
  using namespace octahedral_detail;
  glm::vec2 p(fromSnorm16(packed), fromSnorm16(packed >> 16));
  glm::vec3 n(p, 1.0f - std::abs(p.x) - std::abs(p.y));
  if (n.z < 0.0f) {
    const glm::vec2 folded = (1.0f - glm::abs(glm::vec2(n.y, n.x))) * signNotZero(p);
    n.x = folded.x;
    n.y = folded.y;
  }
  return glm::normalize(n);
}

}  // namespace deepimage
