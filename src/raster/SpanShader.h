#pragma once
// SIMD shading of a triangle's fragments, gathered from its row spans: the interpolation
// (depth, perspective-correct uv and normal) and the shading of FragmentShader, trilinear
// texturing included, several fragments at a time, for the SIMD target chosen at run time
// (Highway). Bit-identical to the scalar path: the same operations in the same order from the
// same float edge values (the caller rounds the exact 64-bit ones, as the scalar path does),
// compiled without FMA contraction.
#include <cstdint>

namespace deepimage::raster {

// Fragments gathered before a call; rows are added whole, so a call takes up to
// 2 * kMaxSpan - 1 (a row holds at most kMaxSpan, a tile's width).
inline constexpr int kMaxSpan = 64;

// The per-triangle constants: the exact edge values at an origin pixel's centre and their
// steps one pixel right and one down, and floats (vertex i's value times its 1/w where noted).
struct SpanTriangle {
  int64_t origin[3];
  int64_t stepX[3], stepY[3];
  float invW[3];
  float depthW[3];  // eye depth x 1/w
  float u[3], v[3];
  float uW[3], vW[3];  // uv x 1/w, for the texture derivatives
  float nx[3], ny[3], nz[3];
};

// Constant: the material's colour and alpha, nothing interpolated but depth (visibility only).
enum class SpanMode : uint8_t { Lit, Unlit, Uv, Normal, Constant };

// A texture as the kernel gathers from it: Texture::texels() and its levels' tables.
struct SpanTexture {
  const uint32_t* texels = nullptr;
  const int32_t* levelOffset = nullptr;
  const int32_t* levelWidth = nullptr;
  const int32_t* levelHeight = nullptr;
  int levels = 0;
  float texelsPerUv[2] = {0.0f, 0.0f};  // level 0's size
};

struct SpanShading {
  SpanMode mode;
  bool textured;   // Lit / Unlit only
  float color[4];  // the material's base colour and alpha
  float toLight[3];
  float light[3];
  float ambient[3];
  SpanTexture texture;
  uint32_t constantRgba;  // packSrgb8Alpha8(color), for SpanMode::Constant
};

// Fragments of one triangle, gathered from its row spans (so that short spans still fill
// the vectors): each one's column and row from the triangle's origin pixel. The shader works
// out their exact edge values from those, a vector at a time, and rounds them to float as the
// scalar path does; for textures also those one pixel right and one down (for the uv
// derivatives).
struct SpanInput {
  // Up to 2 * kMaxSpan - 1: fragments are added a row at a time, and shaded once kMaxSpan or
  // more are waiting; room past the last for whole vectors.
  static constexpr int kCapacity = 2 * kMaxSpan + 16;
  alignas(64) int32_t dx[kCapacity] = {};
  alignas(64) int32_t dy[kCapacity] = {};
  int n = 0;
};

// The fragments' packed colour and depth.
struct SpanResult {
  alignas(64) float depth[SpanInput::kCapacity];
  alignas(64) uint32_t rgba[SpanInput::kCapacity];
};

void shadeSpan(const SpanTriangle& t, const SpanShading& shading, const SpanInput& in,
               SpanResult& out);

// Hits of one material on any triangles (a ray tracer's), one a lane, their attributes already
// interpolated: uv, its change one pixel right and one down (read only when textured, for the
// mip level) and the normal before normalizing. Shaded as shadeSpan shades a fragment with the
// same attributes, so a caller that interpolates like FragmentShader's caller agrees with it
// to the bit.
struct HitShadeInput {
  static constexpr int kCapacity = 64;  // a whole number of vectors on every target
  alignas(64) float u[kCapacity] = {}, v[kCapacity] = {};
  alignas(64) float dudx[kCapacity] = {}, dvdx[kCapacity] = {};
  alignas(64) float dudy[kCapacity] = {}, dvdy[kCapacity] = {};
  alignas(64) float nx[kCapacity] = {}, ny[kCapacity] = {}, nz[kCapacity] = {};
  // Lanes from n to the end of its vector are shaded too: they must hold finite values
  // (texture gathers index by them), which zeros are.
  int n = 0;
};

// rgba: room for n rounded up to whole vectors (HitShadeInput::kCapacity always is).
void shadeHits(const SpanShading& shading, const HitShadeInput& in, uint32_t* rgba);

}  // namespace deepimage::raster
