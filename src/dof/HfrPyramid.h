#pragma once
// HFR's levels (thesis section 8.5.2-8.5.3): each a grid of cells, each cell a depth-sorted list
// of at most `capacity` discs. Level 0 is shared; the foreground and background pyramids build
// level l + 1 from level l by merging 2x2 cells, keeping only discs of radius >= 2^l.
#include <cstdint>
#include <vector>

#include "deepimage/DeepImage.h"
#include "deepimage/DofHfr.h"
#include "deepimage/ThinLens.h"
#include "dof/HfrDisc.h"

namespace deepimage::dof {

struct HfrLevel {
  int level = 0;
  int width = 0, height = 0;  // cells
  int capacity = 0;
  std::vector<Disc> discs;  // cell (x, y)'s list starts at (y * width + x) * capacity
  std::vector<uint8_t> counts;

  float cellSide() const { return float(1 << level); }
  size_t cell(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
  const Disc* list(int x, int y) const { return discs.data() + cell(x, y) * size_t(capacity); }
};

struct HfrPyramids {
  HfrLevel centre;                   // level 0
  std::vector<HfrLevel> foreground;  // levels 1.. (index 0 is level 1)
  std::vector<HfrLevel> background;
};

// Builds level 0 and both pyramids, then truncates each level to the discs it composites.
HfrPyramids buildHfrPyramids(const DeepImage& image, const ThinLens& lens,
                             const HfrOptions& options);

}  // namespace deepimage::dof
