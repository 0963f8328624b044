#pragma once
// A capture with normals, for the mipmap's tests and benchmark until the rasterizer writes
// normals itself (issue 18): the scene rendered twice through one view, lit and with normal
// shading. Both renders give every pixel the same fragments in the same (primitive) order, so
// the second's colour is the first's normal; each pixel is then sorted front to back. The
// normal is the interpolated world-space shading normal at 8 bits a component.
#include <vector>

#include "deepimage/DeepImage.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Scene.h"
#include "sampling/FragmentGeometry.h"

namespace deepimage::mipmap {

struct CaptureWithNormals {
  DeepImage image;  // sorted
  std::vector<sampling::FragmentGeometry> geometry;
  sampling::CaptureCamera camera;

  sampling::GeometricDeepImage view() const { return {image, geometry, camera}; }
};

CaptureWithNormals captureWithNormals(const Scene& scene, const Camera& camera, int width,
                                      int height, Shading shading = Shading::Lit);

// The scene's default view direction, orthographic, framing its bounding sphere.
Camera orthographicFraming(const Scene& scene);

}  // namespace deepimage::mipmap
