#pragma once
// Compositing a pixel's fragments (thesis section 2.2) in linear light: fragments carry
// straight sRGB8_ALPHA8 colour (Fragment.h), decoded by table; the result and the background
// are linear and premultiplied. `over` walks back to front (eq 2.1); `under` walks front to back
// and keeps the remaining visibility (eq 2.2-2.3), which lets a caller stop early.
#include <glm/glm.hpp>
#include <span>

#include "deepimage/Fragment.h"

namespace deepimage {

// One `over` step: the fragment in front of what is composited so far. Every technique calls
// this same function in the same order, which is what makes their images bit-identical.
inline glm::vec4 overStep(glm::vec4 c, uint32_t rgba) {
  const glm::vec4 f = unpackSrgb8Alpha8(rgba);
  return glm::vec4(glm::vec3(f) * f.a + glm::vec3(c) * (1.0f - f.a), f.a + c.a * (1.0f - f.a));
}

// sorted: front to back (ascending Fragment::key).
inline glm::vec4 compositeOver(std::span<const Fragment> sorted, glm::vec4 background) {
  glm::vec4 c = background;
  for (size_t i = sorted.size(); i-- > 0;) c = overStep(c, sorted[i].rgba);
  return c;
}

// The front-to-back accumulator: add fragments nearest first, then finish over a background.
struct UnderAccumulator {
  glm::vec3 color{0.0f};
  float visibility = 1.0f;  // product of (1 - alpha) so far

  void add(const Fragment& fragment) { add(fragment.rgba); }
  void add(uint32_t rgba) {
    const glm::vec4 f = unpackSrgb8Alpha8(rgba);
    color += glm::vec3(f) * (f.a * visibility);
    visibility *= 1.0f - f.a;
  }
  glm::vec4 finish(glm::vec4 background) const {
    return {color + glm::vec3(background) * visibility, 1.0f - visibility * (1.0f - background.a)};
  }
};

inline glm::vec4 compositeUnder(std::span<const Fragment> sorted, glm::vec4 background) {
  UnderAccumulator acc;
  for (const Fragment& f : sorted) acc.add(f);
  return acc.finish(background);
}

}  // namespace deepimage
