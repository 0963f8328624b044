#pragma once
// Depth of field by ray marching depth-peeled layers ("Rays": Lee, Eisemann and Seidel 2010, as
// thesis section 8.6 ran it): the first few fragments of every pixel become layers, N-buffers
// bound each ray's footprint, and jittered rays through the thin lens march the layers in image
// space, refining every crossing by binary search (docs/DOF.md).
#include <cstdint>
#include <span>

#include "deepimage/DeepImage.h"
#include "deepimage/Image.h"
#include "deepimage/ThinLens.h"

namespace deepimage {

struct RaysOptions {
  int layers = 4;        // depth-peeled layers: the first fragments of each sorted list
  int rays = 16;         // jittered lens samples a pixel
  int maxSteps = 100;    // march steps a ray takes at most (skips and descents count)
  int refinements = 12;  // binary-search halvings of each crossing
  int threads = 0;       // worker threads; 0: all cores
  // Each fragment's extra light beyond 8 bits (DofDeepImage::hdr), or empty: bright light.
  std::span<const uint32_t> hdr;
};

struct RaysStats {
  uint64_t rays = 0;
  uint64_t steps = 0;      // march steps over all rays
  uint64_t hits = 0;       // surfaces composited over all rays
  uint64_t truncated = 0;  // rays stopped by maxSteps before the far end or saturation
  double buildMs = 0.0;    // peeling and the N-buffers
  double traceMs = 0.0;
};

// `sorted` must be sorted (DeepImage::sortPixels); lens gives each depth its CoC in pixels of
// this image's height. Returns linear, premultiplied RGBA, colour unclamped, like renderHfr.
Image renderRays(const DeepImage& sorted, const ThinLens& lens, const RaysOptions& options = {},
                 RaysStats* stats = nullptr);

}  // namespace deepimage
