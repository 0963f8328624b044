#pragma once
// N-buffers (Decoret 2005) over depth-peeled layers: level i holds, for every pixel (x, y) and
// layer, the least and greatest w = 1/depth of that layer over the square [x, x + 2^i) x
// [y, y + 2^i). Any box up to 2^(i+1) pixels a side is then bounded by four look-ups, which is
// how Rays skips the stretches of a ray's footprint that no surface can be in.
#include <vector>

#include "dof/PeeledLayers.h"

namespace deepimage::dof {

struct WRange {
  float least = INFINITY;  // empty: least > greatest
  float greatest = -INFINITY;
  bool overlaps(float lo, float hi) const { return least <= hi && greatest >= lo; }
};

class NBuffers {
 public:
  // Levels 1..topLevel are stored; level 0 reads the layers themselves.
  NBuffers(const PeeledLayers& layers, int topLevel);

  int topLevel() const { return mTop; }
  // The range of each layer's w over the box [x0, x1] x [y0, y1] (clipped to the image), into
  // out[0 .. layer count). A box larger than 2^(topLevel+1) a side takes more look-ups.
  void bound(int x0, int y0, int x1, int y1, WRange* out) const;

 private:
  const WRange* level(int i, int x, int y) const {
    return mLevels[size_t(i - 1)].data() +
           (size_t(y) * size_t(mLayers.width) + size_t(x)) * size_t(mLayers.count);
  }
  void merge(int i, int x, int y, WRange* out) const;

  const PeeledLayers& mLayers;
  int mTop;
  std::vector<std::vector<WRange>> mLevels;
};

}  // namespace deepimage::dof
