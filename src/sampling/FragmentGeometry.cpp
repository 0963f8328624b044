#include "sampling/FragmentGeometry.h"

#include <cmath>

#include "deepimage/Octahedral.h"

namespace deepimage::sampling {

uint32_t encodeOctahedral(glm::vec3 n) {
  return deepimage::encodeOctahedral(n);
}
glm::vec3 decodeOctahedral(uint32_t packed) {
  return deepimage::decodeOctahedral(packed);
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
