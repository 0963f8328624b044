#pragma once
// What a deep image needs beside its fragments to be read as geometry (thesis 7.2): each
// fragment's eye-space normal and the capture camera that turns pixel + depth into a point.
// The 8-byte Fragment stays what the OIT techniques sort; geometry rides in a parallel array.
#include <cstdint>
#include <glm/glm.hpp>
#include <span>

#include "deepimage/Camera.h"
#include "deepimage/DeepImage.h"

namespace deepimage::sampling {

// A unit normal in 2x16-bit octahedral form (x in the low half): 32 bits, error < 0.0001 rad.
uint32_t encodeOctahedral(glm::vec3 n);
glm::vec3 decodeOctahedral(uint32_t packed);

// Parallel to DeepImage::fragments(): geometry[i] belongs to fragments()[i].
struct FragmentGeometry {
  uint32_t normal = 0;  // eye space, octahedral; facing the camera has z > 0
};
static_assert(sizeof(FragmentGeometry) == 4);

// The capture: eye space is right-handed looking down -z, a fragment's depth is -z_eye (as the
// rasterizer writes it), row 0 is the top of the image and pixel centres sit at +0.5.
struct CaptureCamera {
  Projection projection = Projection::Orthographic;
  int width = 0;
  int height = 0;
  float fovYDegrees = 60.0f;  // perspective
  float orthoHeight = 2.0f;   // orthographic: eye-space height of the image

  static CaptureCamera from(const Camera& camera, int width, int height);
  // The eye-space point at depth on the ray through image position (px, py) in pixels.
  glm::vec3 eyePosition(float px, float py, float depth) const;
  glm::vec3 pixelCentre(int x, int y, float depth) const {
    return eyePosition(float(x) + 0.5f, float(y) + 0.5f, depth);
  }
  // Eye-space width of one pixel at depth (constant when orthographic).
  float pixelSize(float depth) const;
};

// A sorted deep image read as geometry; the spans must outlive it.
struct GeometricDeepImage {
  const DeepImage& image;  // sortPixels() called: front to back in every pixel
  std::span<const FragmentGeometry> geometry;
  CaptureCamera camera;

  glm::vec3 normal(uint64_t fragment) const { return decodeOctahedral(geometry[fragment].normal); }
  glm::vec3 position(uint64_t fragment, int x, int y) const {
    return camera.pixelCentre(x, y, image.fragments()[fragment].depth);
  }
};

}  // namespace deepimage::sampling
