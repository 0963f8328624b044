#pragma once
// The deep image the depth-of-field methods read, as `dof` and `bench --table dof` capture it:
// every fragment through the CPU backend's linearized LFB, each pixel sorted; for a scene that
// emits (Material::emission), two rasterizer passes and the HDR side stream (DofHdr.h).
#include <functional>

#include "deepimage/Backend.h"
#include "deepimage/DofHdr.h"
#include "deepimage/Lfb.h"
#include "deepimage/Scene.h"
#include "util/Timing.h"

namespace deepimage::cli {

inline FrameOptions dofFrameOptions(int width, int height, int threads) {
  FrameOptions options;
  options.width = width;
  options.height = height;
  options.threads = threads;
  options.layout = LfbLayout::Linearized;
  options.readCounts = false;
  return options;
}

// Sorted, with the HDR stream where the scene emits. sortMs: the sort's share of the time.
inline DofDeepImage captureDofDeepImage(const Scene& scene, const View& view,
                                        const FrameOptions& options, double* sortMs = nullptr) {
  DofDeepImage out;
  if (largestEmission(scene) > 1.0f) {
    RasterOptions raster;
    raster.width = options.width;
    raster.height = options.height;
    raster.threads = options.threads;
    raster.progress = options.progress;
    out = captureHdrDeepImage(scene, view, raster);
    if (sortMs) *sortMs = 0.0;  // inside the capture
    return out;
  }
  const std::unique_ptr<Backend> backend = makeBackend(BackendKind::Cpu);
  backend->check(options);
  Frame frame;
  backend->capture(scene, view, options, frame);
  out.deep = backend->readDeepImage(options);
  const auto start = util::Clock::now();
  out.deep.sortPixels();
  if (sortMs) *sortMs = util::msSince(start);
  return out;
}

}  // namespace deepimage::cli
