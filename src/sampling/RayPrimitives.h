#pragma once
// The primitives connected fragments become (thesis 7.5, Fig 7.15): triangles (three
// connecting fragments), quads (silhouette groups) and bilinear patches (four perpendicular
// fragments). Every intersection reports its ray parameter and the weight of each corner, so
// colour and normal interpolate the same way whatever the primitive.
#include <array>
#include <glm/glm.hpp>
#include <optional>

namespace deepimage::sampling {

struct Ray {
  glm::vec3 origin;
  glm::vec3 direction;  // need not be unit length; t is in its units
};

struct PrimitiveHit {
  float t = 0.0f;
  std::array<float, 4> weights{};  // sums to 1; corner 3 is 0 for a triangle
};

// Moller-Trumbore; both faces; hits with t in (tMin, tMax).
std::optional<PrimitiveHit> intersectTriangle(const Ray& ray, const glm::vec3& a,
                                              const glm::vec3& b, const glm::vec3& c, float tMin,
                                              float tMax);

// A planar quad a, b, c, d in ring order, as the triangles a-b-c and a-c-d; the weights are
// the hit triangle's barycentrics (the quad's corners by ring position).
std::optional<PrimitiveHit> intersectQuad(const Ray& ray, const glm::vec3& a, const glm::vec3& b,
                                          const glm::vec3& c, const glm::vec3& d, float tMin,
                                          float tMax);

// The bilinear patch P(u, v) = (1-u)(1-v) p00 + u(1-v) p10 + (1-u)v p01 + uv p11, exactly
// (Ramsey, Potter and Hansen 2004: two of the three ray equations free of t, a quadratic in v,
// then u and t). The nearest hit with t in (tMin, tMax); weights order: p00, p10, p11, p01.
struct PatchHit {
  float t = 0.0f;
  float u = 0.0f;
  float v = 0.0f;
};
std::optional<PatchHit> intersectBilinearPatch(const Ray& ray, const glm::vec3& p00,
                                               const glm::vec3& p10, const glm::vec3& p01,
                                               const glm::vec3& p11, float tMin, float tMax);
inline std::array<float, 4> bilinearWeights(float u, float v) {
  return {(1 - u) * (1 - v), u * (1 - v), u * v, (1 - u) * v};
}

}  // namespace deepimage::sampling
