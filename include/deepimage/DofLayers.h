#pragma once
// Depth of field by layered blur ("Layers": Schedl and Wimmer 2012, as thesis section 8.6 ran
// it): the first four fragments of every pixel are sorted into layers by circle-of-confusion
// interval (the intervals spanning the scene's CoC range, which a min/max depth mipmap gives),
// each layer is blurred by a disc of its CoC, and the layers are composited front to back
// (docs/DOF.md).
#include <cstdint>

#include "deepimage/DeepImage.h"
#include "deepimage/Image.h"
#include "deepimage/ThinLens.h"

namespace deepimage {

struct LayersOptions {
  int layers = 28;  // CoC intervals (thesis: 28)
  int threads = 0;  // worker threads; 0: all cores
  // Each fragment's extra light beyond 8 bits (DofDeepImage::hdr), or empty: bright light.
  std::span<const uint32_t> hdr;
};

struct LayersStats {
  int layers = 0;              // intervals that held fragments (the others cost nothing)
  float largestRadius = 0.0f;  // the largest blur radius used, pixels
  double buildMs = 0.0;        // peeling and the min/max mipmap
  double blurMs = 0.0;         // the layers' blurs and their compositing
};

// `sorted` must be sorted (DeepImage::sortPixels); lens gives each depth its CoC in pixels of
// this image's height. Returns linear, premultiplied RGBA, colour unclamped, like renderHfr.
Image renderLayers(const DeepImage& sorted, const ThinLens& lens, const LayersOptions& options = {},
                   LayersStats* stats = nullptr);

}  // namespace deepimage
