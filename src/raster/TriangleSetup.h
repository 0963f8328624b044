#pragma once
// Geometry stage of the CPU rasterizer: vertex transform, clipping, snapping to fixed point
// with 14 fractional bits, edge set-up with the top-left rule, and binning into screen tiles in
// primitive order.
#include <cstddef>
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "deepimage/Rasterizer.h"
#include "deepimage/Scene.h"

namespace deepimage::raster {

// 14 sub-pixel bits, not GL hardware's usual 8: snapping to 1/256 pixel moved enough edges of
// sub-pixel geometry to change 4% of the power plant's pixels at 128x72 against exact
// ray-triangle tests (the Embree peer); at 1/16384 it changes 0.04-0.4%. Coordinates stay
// below 2^29 (viewport plus guard band), so edge products fit in 64 bits.
inline constexpr int kSubPixelBits = 14;
inline constexpr int32_t kSubPixel = 1 << kSubPixelBits;
inline constexpr int kTileSize = 64;
static_assert(16384 / kTileSize <= 256, "a tile's column and row fit in 8 bits");
// Window coordinates stay within this many pixels of the viewport (see Clipper.h).
inline constexpr float kGuardBandPixels = 16384.0f;

// A triangle ready to rasterize. Window coordinates have y pointing down (row 0 at the top).
// Edge i is the one opposite vertex i; its function is positive inside.
// What coverage needs comes first, in the first 44 bytes: the counting pass reads nothing else.
// Two cache lines, aligned: a counting pass reads only the first (coverage: the vertices,
// bounds and edge biases), a shading pass both.
struct alignas(64) SetupTriangle {
  // Not zeroed by emplace_back() (as `= default` would be): the set-up writes every member,
  // and zeroing each triangle first measured about 5% of the geometry stage.
  SetupTriangle() {}
  int32_t x[3], y[3];              // fixed point, kSubPixelBits fractional bits
  int16_t minX, minY, maxX, maxY;  // inclusive pixel bounds, clamped to the viewport
  uint8_t edgeBias[3];             // 0 for top and left edges (inclusive), 1 for the others
  uint32_t material;
  float invW[3];
  float eyeDepth[3];
  glm::vec2 uv[3];
  glm::vec3 normal[3];  // world space
};
static_assert(sizeof(SetupTriangle) == 128, "a set-up triangle is two cache lines");
// The coverage's members, all in the first line.
static_assert(offsetof(SetupTriangle, edgeBias) + 3 <= 64);

struct GeometryStats {
  uint64_t submitted = 0;
  uint64_t rejected = 0;
  uint64_t clipped = 0;
};

struct Geometry {
  int width = 0;
  int height = 0;
  int tilesX = 0;
  int tilesY = 0;
  // Set-up triangles in chunks of submission order, kept where they were written: copying
  // them into one array cost more (fresh pages) than everything else in the set-up.
  std::vector<std::vector<SetupTriangle>> chunks;
  // Per chunk, each triangle's tiles, packed (first column | last column << 8 | first row << 16
  // | last row << 24): what the binning reads, four bytes a triangle instead of a cache line.
  std::vector<std::vector<uint32_t>> chunkTiles;
  std::vector<std::vector<const SetupTriangle*>> bins;  // per tile, in primitive order
  uint64_t triangleCount = 0;
  GeometryStats stats;
  // The binning's per-group counts: scratch, kept with the rest.
  std::vector<uint32_t> places;
};

// Sets up the view's triangles into g, reusing the vectors g holds from an earlier frame (their
// capacity, not their contents): memory written every frame then stays mapped and warm.
void setupGeometry(const Scene& scene, const View& view, int width, int height, CullMode cull,
                   Geometry& g);

}  // namespace deepimage::raster
