#include "sampling/FragmentGeometry.h"

#include <cmath>

namespace deepimage::sampling {
namespace {

glm::vec2 signNotZero(glm::vec2 v) {
  return {v.x >= 0.0f ? 1.0f : -1.0f, v.y >= 0.0f ? 1.0f : -1.0f};
}

uint32_t toSnorm16(float v) {
  return uint32_t(int32_t(std::lround(glm::clamp(v, -1.0f, 1.0f) * 32767.0f))) & 0xffffu;
}
float fromSnorm16(uint32_t bits) {
  return glm::max(float(int16_t(uint16_t(bits))) / 32767.0f, -1.0f);
}

}  // namespace

// Project onto the octahedron |x| + |y| + |z| = 1, fold the lower half over the diagonals.
uint32_t encodeOctahedral(glm::vec3 n) {
  n /= std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  glm::vec2 p(n.x, n.y);
  if (n.z < 0.0f) p = (1.0f - glm::abs(glm::vec2(p.y, p.x))) * signNotZero(p);
  return toSnorm16(p.x) | (toSnorm16(p.y) << 16);
}

glm::vec3 decodeOctahedral(uint32_t packed) {
  glm::vec2 p(fromSnorm16(packed), fromSnorm16(packed >> 16));
  glm::vec3 n(p, 1.0f - std::abs(p.x) - std::abs(p.y));
  if (n.z < 0.0f) {
    const glm::vec2 folded = (1.0f - glm::abs(glm::vec2(n.y, n.x))) * signNotZero(p);
    n.x = folded.x;
    n.y = folded.y;
  }
  return glm::normalize(n);
}

CaptureCamera CaptureCamera::from(const Camera& camera, int width, int height) {
  CaptureCamera c;
  c.projection = camera.projection;
  c.width = width;
  c.height = height;
  c.fovYDegrees = camera.fovYDegrees;
  c.orthoHeight = camera.orthoHeight;
  return c;
}

glm::vec3 CaptureCamera::eyePosition(float px, float py, float depth) const {
  const float aspect = float(width) / float(height);
  const float ndcX = 2.0f * px / float(width) - 1.0f;
  const float ndcY = 1.0f - 2.0f * py / float(height);
  const float halfHeight = projection == Projection::Orthographic
                               ? 0.5f * orthoHeight
                               : depth * std::tan(glm::radians(fovYDegrees) * 0.5f);
  return {ndcX * halfHeight * aspect, ndcY * halfHeight, -depth};
}

float CaptureCamera::pixelSize(float depth) const {
  if (projection == Projection::Orthographic) return orthoHeight / float(height);
  return 2.0f * depth * std::tan(glm::radians(fovYDegrees) * 0.5f) / float(height);
}

}  // namespace deepimage::sampling
