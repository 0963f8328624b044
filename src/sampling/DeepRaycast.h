#pragma once
// Deep image reprojection by raycasting (thesis 7.5): the connected groups of every overlapping
// 2x2 tile become triangles (three perpendicular fragments), bilinear patches (four) and quads
// (silhouette groups); rays from a new view walk the tiles between pixel centres by
// Amanatides-Woo, optionally leaping over empty space, keep every hit and composite them in
// depth order, so transparent surfaces reproject too. Fragments that connect to nothing are
// not drawn (the thesis errs "on the side of simplicity"). The quads mode is the naive
// baseline of Fig 7.1(a): every fragment a projection-aligned quad filling its pixel.
#include <cstdint>
#include <glm/glm.hpp>
#include <memory>
#include <vector>

#include "deepimage/Camera.h"
#include "deepimage/Image.h"
#include "sampling/RayPrimitives.h"
#include "sampling/TileSweep.h"

namespace deepimage::sampling {

struct RaycastOptions {
  ConnectParams connect;
  bool quadsOnly = false;
  bool spaceLeaping = true;
  // The coarse grid: cells of 8 x 8 pixels by as deep as they are wide (at the middle depth),
  // or by 1 / leapDepthCells of the depth range when that is set.
  int leapCellPixels = 8;
  int leapDepthCells = 0;
  glm::vec4 background{0.0f};
};

struct RaycastStats {
  uint64_t primitives = 0;       // triangles, patches and quads built from the groups
  uint64_t lonelyFragments = 0;  // fragments in no group of two or more: not drawn
  uint64_t coveredPixels = 0;    // capture pixels with a fragment
  uint64_t lostPixels = 0;       // of those, pixels with a lonely fragment: not reproduced
  // The share of covered pixels lost to fragments that connect to nothing.
  double lostPixelShare() const {
    return coveredPixels ? double(lostPixels) / double(coveredPixels) : 0.0;
  }
  uint64_t hits = 0;
  uint64_t tilesVisited = 0;
  uint64_t leaps = 0;
};

// A view's rays through image positions (px, py) in pixels, in the capture's eye space:
// worldToCapture is the capture camera's view matrix. The view's constants are worked out once.
class ViewRays {
 public:
  ViewRays(const Camera& view, int width, int height, const glm::mat4& worldToCapture);
  Ray at(float px, float py) const;

 private:
  Camera mView;
  glm::mat4 mWorldToCapture, mEyeToWorld;
  float mWidth, mHeight, mAspect, mTanHalf;
};
Ray viewRay(const Camera& view, int width, int height, float px, float py,
            const glm::mat4& worldToCapture);

// A deep image made ready for raycasting: connectivity, primitives and the leap grid, built
// once (in parallel) and then rendered from any number of views. `deep` must outlive it.
class DeepRaycaster {
 public:
  DeepRaycaster(const GeometricDeepImage& deep, const RaycastOptions& options);
  ~DeepRaycaster();
  // Renders width x height pixels of `view`, one ray through each pixel centre; rows in
  // parallel. The result is premultiplied, as a resolve's.
  Image render(const glm::mat4& worldToCapture, const Camera& view, int width, int height,
               RaycastStats* stats = nullptr) const;
  const RaycastStats& setupStats() const;  // primitives, lonely fragments, lost pixels
  // Per capture pixel (row-major), 1 where a fragment connects to nothing (the pixels
  // setupStats().lostPixels counts); empty in the quads mode, which loses nothing.
  const std::vector<uint8_t>& lostPixelMask() const;

 private:
  struct Prepared;
  std::unique_ptr<Prepared> m;
};

// DeepRaycaster(deep, options).render(...): setup and render in one call.
Image raycastDeepImage(const GeometricDeepImage& deep, const glm::mat4& worldToCapture,
                       const Camera& view, int width, int height, const RaycastOptions& options,
                       RaycastStats* stats = nullptr);

}  // namespace deepimage::sampling
