#include "dof/NBuffers.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <bit>

namespace deepimage::dof {

NBuffers::NBuffers(const PeeledLayers& layers, int topLevel) : mLayers(layers) {
  const int side = std::max({layers.width, layers.height, 1});
  mTop = std::clamp(topLevel, 0, int(std::bit_width(unsigned(side))) - 1);
  const int w = layers.width, h = layers.height, k = layers.count;
  for (int i = 1; i <= mTop; ++i) {
    std::vector<WRange> next(size_t(w) * size_t(h) * size_t(k));
    const int half = 1 << (i - 1);
    tbb::parallel_for(0, h, [&](int y) {
      for (int x = 0; x < w; ++x) {
        WRange* out = next.data() + (size_t(y) * size_t(w) + size_t(x)) * size_t(k);
        // The square of side 2^i is four of side 2^(i-1); those past the image add nothing.
        for (int dy = 0; dy <= half; dy += half)
          for (int dx = 0; dx <= half; dx += half) {
            const int sx = x + dx, sy = y + dy;
            if (sx >= w || sy >= h) continue;
            if (i == 1) {
              for (int l = 0; l < k; ++l) {
                const float v = layers.at(l, sx, sy).w;
                if (v == 0.0f) continue;
                out[l].least = std::min(out[l].least, v);
                out[l].greatest = std::max(out[l].greatest, v);
              }
            } else {
              const WRange* in = level(i - 1, sx, sy);
              for (int l = 0; l < k; ++l) {
                out[l].least = std::min(out[l].least, in[l].least);
                out[l].greatest = std::max(out[l].greatest, in[l].greatest);
              }
            }
          }
      }
    });
    mLevels.push_back(std::move(next));
  }
}

void NBuffers::merge(int i, int x, int y, WRange* out) const {
  const int k = mLayers.count;
  if (i == 0) {
    for (int l = 0; l < k; ++l) {
      const float v = mLayers.at(l, x, y).w;
      if (v == 0.0f) continue;
      out[l].least = std::min(out[l].least, v);
      out[l].greatest = std::max(out[l].greatest, v);
    }
    return;
  }
  const WRange* in = level(i, x, y);
  for (int l = 0; l < k; ++l) {
    out[l].least = std::min(out[l].least, in[l].least);
    out[l].greatest = std::max(out[l].greatest, in[l].greatest);
  }
}

void NBuffers::bound(int x0, int y0, int x1, int y1, WRange* out) const {
  for (int l = 0; l < mLayers.count; ++l) out[l] = WRange{};
  x0 = std::max(x0, 0), y0 = std::max(y0, 0);
  x1 = std::min(x1, mLayers.width - 1), y1 = std::min(y1, mLayers.height - 1);
  if (x0 > x1 || y0 > y1) return;
  const int side = std::max(x1 - x0, y1 - y0) + 1;
  const int i = std::min(int(std::bit_width(unsigned(side))) - 1, mTop);
  const int s = 1 << i;
  // Squares of side s from (x0, y0) on, the last of each row and column pulled back inside the
  // box where it is wide enough (min and max do not mind counting twice); along a side shorter
  // than s the square reaches past the box, which only widens the bound.
  for (int y = y0;; y += s) {
    const int sy = std::max(std::min(y, y1 - s + 1), y0);
    for (int x = x0;; x += s) {
      merge(i, std::max(std::min(x, x1 - s + 1), x0), sy, out);
      if (x + s > x1) break;
    }
    if (y + s > y1) break;
  }
}

}  // namespace deepimage::dof
