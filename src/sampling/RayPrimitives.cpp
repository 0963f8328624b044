#include "sampling/RayPrimitives.h"

#include <algorithm>
#include <cmath>

namespace deepimage::sampling {

std::optional<PrimitiveHit> intersectTriangle(const Ray& ray, const glm::vec3& a,
                                              const glm::vec3& b, const glm::vec3& c, float tMin,
                                              float tMax) {
  const glm::vec3 e1 = b - a, e2 = c - a;
  const glm::vec3 p = glm::cross(ray.direction, e2);
  const float det = glm::dot(e1, p);
  // det is |direction| |e1 x e2| times the cosine of the angle between the ray and the plane's
  // normal. Grazing rays (under 1e-4: 0.006 degrees) miss: a ray from the capture camera runs
  // along a silhouette quad's side (front and back fragment of one pixel), in its plane up
  // to rounding, where a hit would be noise.
  const glm::vec3 n = glm::cross(e1, e2);
  if (det * det <= 1e-8f * glm::dot(n, n) * glm::dot(ray.direction, ray.direction) || det == 0.0f)
    return std::nullopt;
  const float inv = 1.0f / det;
  const glm::vec3 s = ray.origin - a;
  const float u = glm::dot(s, p) * inv;
  // Edges closed by a hair: a ray through a capture pixel centre meets its fragment exactly at
  // a corner, where rounding alone would otherwise miss every primitive of the tile.
  constexpr float kEdge = 1e-4f;
  if (u < -kEdge || u > 1.0f + kEdge) return std::nullopt;
  const glm::vec3 q = glm::cross(s, e1);
  const float v = glm::dot(ray.direction, q) * inv;
  if (v < -kEdge || u + v > 1.0f + kEdge) return std::nullopt;
  const float t = glm::dot(e2, q) * inv;
  if (!(t > tMin && t < tMax)) return std::nullopt;
  return PrimitiveHit{t, {1.0f - u - v, u, v, 0.0f}};
}

std::optional<PrimitiveHit> intersectQuad(const Ray& ray, const glm::vec3& a, const glm::vec3& b,
                                          const glm::vec3& c, const glm::vec3& d, float tMin,
                                          float tMax) {
  if (auto h = intersectTriangle(ray, a, b, c, tMin, tMax)) return h;
  if (auto h = intersectTriangle(ray, a, c, d, tMin, tMax)) {
    // Barycentrics of a, c, d onto the ring a, b, c, d.
    return PrimitiveHit{h->t, {h->weights[0], 0.0f, h->weights[1], h->weights[2]}};
  }
  return std::nullopt;
}

namespace {

// Roots of a v^2 + b v + c = 0 in double precision; a ~ 0 falls back to the linear root.
int solveQuadratic(double a, double b, double c, double roots[2]) {
  const double scale = std::max({std::abs(a), std::abs(b), std::abs(c)});
  if (scale == 0.0) return 0;
  if (std::abs(a) <= 1e-12 * scale) {
    if (std::abs(b) <= 1e-12 * scale) return 0;
    roots[0] = -c / b;
    return 1;
  }
  const double disc = b * b - 4.0 * a * c;
  if (disc < 0.0) return 0;
  // The numerically stable pair: no cancellation between b and the root of the discriminant.
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  roots[0] = q / a;
  roots[1] = q != 0.0 ? c / q : roots[0];
  return 2;
}

}  // namespace

std::optional<PatchHit> intersectBilinearPatch(const Ray& ray, const glm::vec3& p00,
                                               const glm::vec3& p10, const glm::vec3& p01,
                                               const glm::vec3& p11, float tMin, float tMax) {
  // P(u, v) = A uv + B u + C v + D.
  const glm::dvec3 A = glm::dvec3(p11) - glm::dvec3(p10) - glm::dvec3(p01) + glm::dvec3(p00);
  const glm::dvec3 B = glm::dvec3(p10) - glm::dvec3(p00);
  const glm::dvec3 C = glm::dvec3(p01) - glm::dvec3(p00);
  const glm::dvec3 D = glm::dvec3(p00) - glm::dvec3(ray.origin);
  const glm::dvec3 q = glm::dvec3(ray.direction);
  // Eliminate t with the ray's dominant axis k: for the other two axes i,
  // (A_i q_k - A_k q_i) uv + (B_i q_k - B_k q_i) u + (C_i q_k - C_k q_i) v + (D_i q_k - D_k q_i) =
  // 0.
  int k = 0;
  if (std::abs(q.y) > std::abs(q[k])) k = 1;
  if (std::abs(q.z) > std::abs(q[k])) k = 2;
  if (q[k] == 0.0) return std::nullopt;
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  const double a1 = A[i] * q[k] - A[k] * q[i], b1 = B[i] * q[k] - B[k] * q[i];
  const double c1 = C[i] * q[k] - C[k] * q[i], d1 = D[i] * q[k] - D[k] * q[i];
  const double a2 = A[j] * q[k] - A[k] * q[j], b2 = B[j] * q[k] - B[k] * q[j];
  const double c2 = C[j] * q[k] - C[k] * q[j], d2 = D[j] * q[k] - D[k] * q[j];
  // From the first, u = -(c1 v + d1) / (a1 v + b1); into the second, a quadratic in v.
  double roots[2];
  const int n = solveQuadratic(a2 * c1 - a1 * c2, a2 * d1 - a1 * d2 + b2 * c1 - b1 * c2,
                               b2 * d1 - b1 * d2, roots);
  std::optional<PatchHit> best;
  constexpr double kEps = 1e-4;  // closed by a hair, as the triangle's edges
  for (int r = 0; r < n; ++r) {
    const double v = roots[r];
    if (v < -kEps || v > 1.0 + kEps) continue;
    // u from whichever equation is better conditioned at this v.
    const double den1 = a1 * v + b1, den2 = a2 * v + b2;
    const double u =
        std::abs(den1) >= std::abs(den2) ? -(c1 * v + d1) / den1 : -(c2 * v + d2) / den2;
    if (!std::isfinite(u) || u < -kEps || u > 1.0 + kEps) continue;
    const glm::dvec3 p = A * (u * v) + B * u + C * v + D;  // the hit relative to the origin
    const double t = p[k] / q[k];
    if (!(t > double(tMin) && t < double(tMax))) continue;
    if (!best || t < double(best->t))
      best = PatchHit{float(t), float(std::clamp(u, 0.0, 1.0)), float(std::clamp(v, 0.0, 1.0))};
  }
  return best;
}

}  // namespace deepimage::sampling
