#pragma once
// The Embree peer's attribute interpolation for a batch of hits on any triangles, a vector of
// hits at a time (Highway, the SIMD target chosen at run time): what the peer's scalar path
// works out per hit before FragmentShader::shade, with the same operations in the same order
// (glm's dot, cross and matrix product written out, no FMA contraction), so the SIMD shading
// that follows (raster::shadeHits) gives the scalar path's fragments to the bit.
#include <cstdint>

#include "raster/SpanShader.h"

namespace deepimage::embree {

// Per hit, a lane each: what the caller gathers from the hit's instance and triangle.
struct HitLanes {
  static constexpr int kCapacity = raster::HitShadeInput::kCapacity;
  alignas(64) float bu[kCapacity] = {}, bv[kCapacity] = {};  // Embree's (u, v): of p1 and p2
  alignas(64) float p[9][kCapacity] = {};       // world corners p0, p1, p2: x, y, z each
  alignas(64) float uv[6][kCapacity] = {};      // their uvs a, b, c: u, v each
  alignas(64) float normal[9][kCapacity] = {};  // their object-space normals
  alignas(64) float m[9][kCapacity] = {};       // the instance's normal matrix, column-major
  // Or, where every lane is on one instance, its matrix once (m is then not read).
  bool oneMatrix = false;
  float matrix[9] = {};
  alignas(64) float right[6][kCapacity] = {};      // the ray one pixel right: origin, direction
  alignas(64) float down[6][kCapacity] = {};       // and one pixel down
  alignas(64) int32_t hasUv[kCapacity] = {};       // -1 where the mesh has uvs, else 0
  alignas(64) int32_t hasNormals[kCapacity] = {};  // -1 where it has normals (else flat)
  int n = 0;
};

struct HitNeeds {
  bool uv = false;           // interpolate uv (else zeros)
  bool derivatives = false;  // uv one pixel right and down, on the triangle's plane
  bool normals = false;      // the normal (else zeros)
};

// Fills out's first in.n lanes (and zeros up to the end of their last vector), and out.n.
void interpolateHits(const HitLanes& in, const HitNeeds& needs, raster::HitShadeInput& out);

}  // namespace deepimage::embree
