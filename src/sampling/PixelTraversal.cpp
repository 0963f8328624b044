#include "sampling/PixelTraversal.h"

namespace deepimage::sampling {
namespace {

float tanHalfFov(const CaptureCamera& c) {
  return std::tan(glm::radians(c.fovYDegrees) * 0.5f);
}

}  // namespace

PrismWalls::PrismWalls(const CaptureCamera& c)
    : camera(c),
      mOrtho(c.projection == Projection::Orthographic),
      mAspect(float(c.width) / float(c.height)),
      mTanHalf(tanHalfFov(c)),
      mWidth(float(c.width)),
      mHeight(float(c.height)),
      mInvHalfOrtho(1.0f / (0.5f * c.orthoHeight)),
      mInvAspect(float(c.height) / float(c.width)),
      mInvWidth(1.0f / float(c.width)),
      mInvHeight(1.0f / float(c.height)) {}

}  // namespace deepimage::sampling
