#include "mipmap/TwoPassCapture.h"

#include <algorithm>
#include <numeric>

#include "deepimage/Error.h"
#include "deepimage/ReferenceResolve.h"

namespace deepimage::mipmap {
namespace {

DeepImage render(const Scene& scene, const Camera& camera, int width, int height, Shading shading) {
  RasterOptions o;
  o.width = width;
  o.height = height;
  o.shading = shading;
  DeepImageCapture sink;
  rasterize(scene, View{"capture", camera}, o, sink);
  return sink.finish();
}

}  // namespace

CaptureWithNormals captureWithNormals(const Scene& scene, const Camera& camera, int width,
                                      int height, Shading shading) {
  const DeepImage lit = render(scene, camera, width, height, shading);
  const DeepImage normals = render(scene, camera, width, height, Shading::Normal);
  if (lit.offsets() != normals.offsets())
    throw Error("capture with normals: the two renders of '" + scene.name + "' differ");
  const glm::mat3 toEye(camera.viewMatrix());
  CaptureWithNormals c;
  c.camera = sampling::CaptureCamera::from(camera, width, height);
  std::vector<Fragment> frags(lit.fragmentCount());
  c.geometry.resize(frags.size());
  std::vector<uint32_t> order;
  for (size_t p = 0; p < lit.pixelCount(); ++p) {
    const uint64_t first = lit.offsets()[p], n = lit.count(p);
    order.resize(n);
    std::iota(order.begin(), order.end(), 0u);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
      return lit.fragments()[first + a].key() < lit.fragments()[first + b].key();
    });
    for (uint64_t i = 0; i < n; ++i) {
      frags[first + i] = lit.fragments()[first + order[i]];
      // Normal shading writes n * 0.5 + 0.5 as the colour's codes.
      const glm::vec3 world =
          glm::vec3(unpackRgba8(normals.fragments()[first + order[i]].rgba)) * 2.0f - 1.0f;
      const glm::vec3 eye = toEye * world;
      const float len = glm::length(eye);
      c.geometry[first + i] = {
          sampling::encodeOctahedral(len > 1e-6f ? eye / len : glm::vec3(0, 0, 1))};
    }
  }
  c.image = DeepImage(width, height, lit.offsets(), std::move(frags));
  return c;
}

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

}  // namespace deepimage::mipmap
