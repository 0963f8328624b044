#include "dof/HfrCoverage.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace deepimage::dof {

LevelCoverage levelCoverage(const HfrLevel& level, const ThinLens& lens, const HfrKernel& kernel,
                            float blendFactor, bool bottom, bool top) {
  LevelCoverage out;
  const size_t cells = level.counts.size();
  out.first.resize(cells + 1);
  uint32_t total = 0;
  for (size_t c = 0; c < cells; ++c) out.first[c] = total, total += level.counts[c];
  out.first[cells] = total;
  out.discs.resize(total);
  out.reach.resize(cells);
  const float side = level.cellSide();
  const float threshold = side;  // CoC_t = 2^level
  tbb::parallel_for(0, level.height, [&](int y) {
    for (int x = 0; x < level.width; ++x) {
      const size_t c = level.cell(x, y);
      const Disc* packed = level.list(x, y);
      const glm::vec2 origin(float(x) * side, float(y) * side);
      glm::vec4 box(INFINITY, INFINITY, -INFINITY, -INFINITY);
      for (int i = 0; i < level.counts[c]; ++i) {
        DiscCoverage& d = out.discs[out.first[c] + uint32_t(i)];
        d.radius = std::max(std::abs(lens.cocRadius(packed[i].depth)), HfrKernel::kMinRadius);
        d.radius2 = d.radius * d.radius;
        const WorkDisc unpacked = unpack(packed[i], origin, side);
        d.pos = unpacked.pos;
        d.rgba = unpacked.rgba;
        d.weight = unpacked.weight;
        d.blend = levelBlend(d.radius / threshold, blendFactor, bottom, top);
        d.interiorCount = kernel.discCount(d.radius, INFINITY, INFINITY, INFINITY, INFINITY);
        if (d.blend <= 0.0f) continue;  // never composited: no need to reach for it
        const float r = widenedRadius(d.radius);
        box = {std::min(box.x, d.pos.x - r), std::min(box.y, d.pos.y - r),
               std::max(box.z, d.pos.x + r), std::max(box.w, d.pos.y + r)};
      }
      out.reach[c] = box;
    }
  });
  return out;
}

}  // namespace deepimage::dof
