#pragma once
// Raster-pattern pixel addressing (thesis section 6.4, `tilesIndex`): pixels are numbered in
// 2x8 tiles, the repeating unit of the rasterization order observed on a GTX Titan, so that
// the 32 pixels of a block are the ones a SIMD group touches together.
#include <cstdint>

namespace deepimage::lfb {

inline constexpr int kTileW = 2;
inline constexpr int kTileH = 8;
inline constexpr uint32_t kBlockPixels = 32;

// The viewport padded to whole tiles.
struct TiledViewport {
  int width;   // a multiple of kTileW
  int height;  // a multiple of kTileH
  TiledViewport(int w, int h)
      : width((w + kTileW - 1) / kTileW * kTileW), height((h + kTileH - 1) / kTileH * kTileH) {}
  uint64_t pixels() const { return uint64_t(width) * uint64_t(height); }
};

inline uint32_t tilesIndex(const TiledViewport& vp, uint32_t x, uint32_t y) {
  const uint32_t tx = x / kTileW, ty = y / kTileH;
  const uint32_t sx = x - tx * kTileW, sy = y - ty * kTileH;
  return kTileH * (ty * uint32_t(vp.width) + tx * kTileW) + sy * kTileW + sx;
}

}  // namespace deepimage::lfb
