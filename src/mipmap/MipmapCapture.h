#pragma once
// The capture a deep mipmap is built from in the tests and the benchmark (thesis 7.6: a
// 512x512 orthographic capture of each model): the scene's geometry capture, each fragment's
// eye-space normal beside it (sampling::captureGeometry), through an orthographic camera that
// frames the scene.
#include "deepimage/Camera.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Scene.h"
#include "sampling/GeometryCapture.h"

namespace deepimage::mipmap {

// The scene's default view direction, orthographic, framing its bounding sphere.
Camera orthographicFraming(const Scene& scene);

// The view captured at width x height with normals, sorted front to back.
sampling::GeometricCapture captureForMipmap(const Scene& scene, const Camera& camera, int width,
                                            int height, Shading shading = Shading::Lit);

}  // namespace deepimage::mipmap
