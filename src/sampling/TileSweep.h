#pragma once
// The greedy 2x2 sweep (thesis 7.4, Fig 7.12-7.14): groups of connecting fragments within a
// tile of 2x2 pixels, found in one pass down the four sorted lists. Perpendicular groups join
// fragments of adjacent pixels; silhouette groups join front and back fragments of two pixels.
#include <cstdint>
#include <vector>

#include "sampling/Connect.h"
#include "sampling/FragmentGeometry.h"

namespace deepimage::sampling {

// Separate: disjoint tiles at even origins (mipmapping, Fig 7.12b). Overlapping: a tile at every
// pixel, the closest four pixels to any point between centres (interpolation, Fig 7.12c).
enum class TileMode { Separate, Overlapping };

// A tile's pixels by slot: 0 (x0, y0), 1 (x0 + 1, y0), 2 (x0, y0 + 1), 3 (x0 + 1, y0 + 1).
inline constexpr int kSlotDx[4] = {0, 1, 0, 1};
inline constexpr int kSlotDy[4] = {0, 0, 1, 1};
inline bool diagonalSlots(int a, int b) {
  return a + b == 3;
}

struct FragmentGroup {
  enum class Kind : uint8_t { Perpendicular, Silhouette };
  Kind kind = Kind::Perpendicular;
  uint8_t size = 0;  // 1 to 4; a silhouette group always has 4
  // Member i is fragments()[fragment[i]] in tile slot slot[i]. A silhouette group lists its
  // quad in ring order: A_i, A_j, B_j, B_i (front, front, back, back).
  uint8_t slot[4] = {0, 0, 0, 0};
  uint64_t fragment[4] = {0, 0, 0, 0};
};

// The groups of one tile, in sweep order (front to back), singles included.
void sweepTile(const GeometricDeepImage& deep, int x0, int y0, const ConnectParams& params,
               std::vector<FragmentGroup>& out);
// The same with each fragment's eye-space position and unit normal worked out beforehand
// (indexed as fragments()): what connectTiles does for a whole image, for callers that sweep
// tile by tile themselves (the deep mipmap).
void sweepTile(const GeometricDeepImage& deep, const glm::vec3* positions, const glm::vec3* normals,
               int x0, int y0, const ConnectParams& params, std::vector<FragmentGroup>& out);

struct Connectivity {
  TileMode mode = TileMode::Separate;
  int tilesX = 0;
  int tilesY = 0;
  std::vector<uint64_t> tileOffsets{0};  // tile t's groups: groups[tileOffsets[t] .. t + 1]
  std::vector<FragmentGroup> groups;

  int tileOriginX(int tx) const { return mode == TileMode::Separate ? 2 * tx : tx; }
  int tileOriginY(int ty) const { return mode == TileMode::Separate ? 2 * ty : ty; }
  size_t tileCount() const { return size_t(tilesX) * size_t(tilesY); }
};

// Every tile of the image, rows in parallel.
Connectivity connectTiles(const GeometricDeepImage& deep, TileMode mode,
                          const ConnectParams& params);

}  // namespace deepimage::sampling
