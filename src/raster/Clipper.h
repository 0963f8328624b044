#pragma once
// Homogeneous clipping (Sutherland-Hodgman in clip space, where linear interpolation of
// attributes is exact). Near and far planes always cut; x and y cut only at a guard band well
// outside the viewport, so that fixed-point window coordinates cannot overflow while triangles
// that merely cross the screen edge are left whole for the rasterizer's bounding box.
#include <cstdint>
#include <glm/glm.hpp>

namespace deepimage::raster {

struct ClipVertex {
  glm::vec4 clip;
  glm::vec3 normal;
  glm::vec2 uv;
  float eyeDepth;
};

// Sutherland-Hodgman adds at most one vertex per plane: 3 + 6.
inline constexpr int kMaxClipVertices = 9;

enum ClipPlane : uint32_t {
  kNear = 1u << 0,
  kFar = 1u << 1,
  kLeft = 1u << 2,
  kRight = 1u << 3,
  kBottom = 1u << 4,
  kTop = 1u << 5,
};

// Planes the point is outside of; guard scales the x and y planes (1: the viewport). Inline
// and without a loop: it runs six times per triangle.
inline uint32_t outcode(const glm::vec4& c, float guardX, float guardY) {
  return (c.z + c.w < 0.0f ? kNear : 0u) | (c.w - c.z < 0.0f ? kFar : 0u) |
         (c.x + guardX * c.w < 0.0f ? kLeft : 0u) | (guardX * c.w - c.x < 0.0f ? kRight : 0u) |
         (c.y + guardY * c.w < 0.0f ? kBottom : 0u) | (guardY * c.w - c.y < 0.0f ? kTop : 0u);
}

// Clips a triangle against the planes in mask; returns the vertex count of the convex polygon
// written to out (0 when nothing is left).
int clipTriangle(const ClipVertex in[3], uint32_t mask, float guardX, float guardY,
                 ClipVertex out[kMaxClipVertices]);

}  // namespace deepimage::raster
