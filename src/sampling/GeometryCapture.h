#pragma once
// A render that keeps geometry (thesis 7.2): any LFB layout captures each fragment's eye-space
// normal beside it (Lfb::setGeometryCapture), and the result is a deep image that knows its
// surfaces: the fragments sorted front to back with their normals, and the capture camera.
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "deepimage/Camera.h"
#include "deepimage/DeepImage.h"
#include "deepimage/Lfb.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Scene.h"
#include "sampling/FragmentGeometry.h"

namespace deepimage::sampling {

// Owns what a GeometricDeepImage points at. Movable; deep() is valid while this lives.
struct GeometricCapture {
  DeepImage image;  // sorted: front to back in every pixel
  std::vector<FragmentGeometry> geometry;
  CaptureCamera camera;
  Camera view;  // the capture's camera; its viewMatrix() takes world to capture eye space

  GeometricDeepImage deep() const { return {image, geometry, camera}; }
  glm::mat4 worldToCapture() const { return view.viewMatrix(); }
};

// Sorts each pixel's fragments front to back (Fragment::key) and their normals with them;
// fragments with equal keys order by normal, so every layout's capture gives the same arrays.
void sortWithGeometry(DeepImage& image, std::vector<uint32_t>& normals);

// The LFB's capture (made with setGeometryCapture(true)) as a sorted geometric deep image.
GeometricCapture geometricCapture(const Lfb& lfb, const Camera& camera);

// Captures the view into a fresh LFB of the layout with geometry on, and returns the result.
GeometricCapture captureGeometry(const Scene& scene, const View& view, LfbLayout layout,
                                 const RasterOptions& raster, const LfbOptions& lfbOptions = {});

}  // namespace deepimage::sampling
