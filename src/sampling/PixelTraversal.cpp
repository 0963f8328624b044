#include "sampling/PixelTraversal.h"

namespace deepimage::sampling {
namespace {

float tanHalfFov(const CaptureCamera& c) {
  return std::tan(glm::radians(c.fovYDegrees) * 0.5f);
}

}  // namespace

// Orthographic: x_eye = ndc * halfWidth, a plane of constant x. Perspective: x_eye = ndc *
// tan * aspect * (-z), the plane x + s z = 0 through the eye.
EyePlane PrismWalls::column(float x) const {
  const float aspect = float(camera.width) / float(camera.height);
  const float ndc = 2.0f * x / float(camera.width) - 1.0f;
  if (camera.projection == Projection::Orthographic)
    return {{1.0f, 0.0f, 0.0f}, ndc * 0.5f * camera.orthoHeight * aspect};
  return {{1.0f, 0.0f, ndc * tanHalfFov(camera) * aspect}, 0.0f};
}

EyePlane PrismWalls::row(float y) const {
  const float ndc = 1.0f - 2.0f * y / float(camera.height);
  if (camera.projection == Projection::Orthographic)
    return {{0.0f, 1.0f, 0.0f}, ndc * 0.5f * camera.orthoHeight};
  return {{0.0f, 1.0f, ndc * tanHalfFov(camera)}, 0.0f};
}

glm::vec2 PrismWalls::imagePosition(glm::vec3 eye) const {
  const float aspect = float(camera.width) / float(camera.height);
  const float half = camera.projection == Projection::Orthographic ? 0.5f * camera.orthoHeight
                                                                   : -eye.z * tanHalfFov(camera);
  const float ndcX = eye.x / (half * aspect), ndcY = eye.y / half;
  return {0.5f * (ndcX + 1.0f) * float(camera.width), 0.5f * (1.0f - ndcY) * float(camera.height)};
}

}  // namespace deepimage::sampling
