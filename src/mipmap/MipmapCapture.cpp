#include "mipmap/MipmapCapture.h"

namespace deepimage::mipmap {

Camera orthographicFraming(const Scene& scene) {
  const auto [lo, hi] = scene.bounds();
  const glm::vec3 centre = 0.5f * (lo + hi);
  const float radius = 0.5f * glm::length(hi - lo);
  const Camera& view = scene.views.front().camera;
  Camera c;
  c.projection = Projection::Orthographic;
  c.target = centre;
  c.eye = centre + 3.0f * radius * glm::normalize(view.eye - view.target);
  c.up = view.up;
  c.orthoHeight = 2.05f * radius;
  c.nearPlane = radius;
  c.farPlane = 5.0f * radius;
  return c;
}

sampling::GeometricCapture captureForMipmap(const Scene& scene, const Camera& camera, int width,
                                            int height, Shading shading) {
  RasterOptions o;
  o.width = width;
  o.height = height;
  o.shading = shading;
  return sampling::captureGeometry(scene, View{"capture", camera}, LfbLayout::Linearized, o);
}

}  // namespace deepimage::mipmap
