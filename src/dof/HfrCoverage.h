#pragma once
// What HFR's compositing pass needs of a level's discs, worked out once a disc instead of once
// for each of the up to 25 x 4^level pixels that visit it: position, radius, colour and weight
// (the same float operations the pass used to repeat), level blend and interior count; and each
// cell's box of coverage, so a pixel skips the cells that cannot reach it. The image does not
// change: these are the values the pass computed, and what is skipped cannot cover the pixel.
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "deepimage/ThinLens.h"
#include "dof/HfrKernel.h"
#include "dof/HfrPyramid.h"

namespace deepimage::dof {

struct DiscCoverage {
  glm::vec2 pos;        // unpackPosition of the packed disc
  float radius;         // max(|CoC radius|, kMinRadius)
  float radius2;        // radius * radius
  float blend;          // levelBlend(radius / 2^level, b, bottom, top)
  float interiorCount;  // the kernel's count for a pixel the disc cannot reach past the image
  glm::vec4 rgba;       // unpacked colour (straight) and alpha
  float weight;         // unpacked weight: fragments merged into it
};

struct LevelCoverage {
  std::vector<uint32_t> first;      // a cell's discs are discs[first[c] .. first[c + 1])
  std::vector<DiscCoverage> discs;  // in each cell's list order
  std::vector<glm::vec4> reach;     // a cell's covered box (min x, min y, max x, max y), widened
};

// A radius widened by a thousandth of a pixel and a millionth of itself: a pixel centre outside
// the disc so widened is outside the disc whatever the rounding of the pass's distance.
inline float widenedRadius(float radius) {
  return radius * (1.0f + 1e-6f) + 1e-3f;
}

LevelCoverage levelCoverage(const HfrLevel& level, const ThinLens& lens, const HfrKernel& kernel,
                            float blendFactor, bool bottom, bool top);

}  // namespace deepimage::dof
