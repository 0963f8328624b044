#pragma once
// Depth of field by hierarchical fragment reduction (HFR, thesis section 8.5) on the CPU:
// fragments become discs of their circle of confusion, merged into a foreground and a
// background pyramid and composited front to back with saturation blending (docs/DOF.md).
#include <cstdint>
#include <span>

#include "deepimage/DeepImage.h"
#include "deepimage/Image.h"
#include "deepimage/ThinLens.h"

namespace deepimage {

struct HfrOptions {
  int discsPerCell = 16;     // discs a cell of levels 1 and up keeps (thesis: 16)
  int centreDiscs = 4;       // discs a pixel of the in-focus level 0 keeps (thesis: 4)
  float hardness = 1.5f;     // H of the soft disc edge, eq 8.13
  float blendFactor = 0.5f;  // b of the fade between levels, eq 8.14
  int threads = 0;           // worker threads; 0: all cores
  // Optional HDR side stream (DofHdr.h), parallel to the sorted fragments: each one's extra
  // linear light in RGB9E5, added to its 8-bit colour. Empty: the fragments' colour alone.
  std::span<const uint32_t> hdr;
};

struct HfrStats {
  int levels = 0;        // levels above 0 in each pyramid
  uint64_t discs = 0;    // discs kept over all levels after truncation
  double buildMs = 0.0;  // level 0 and both pyramids
  double compositeMs = 0.0;
};

// `image` must be sorted (DeepImage::sortPixels); lens gives each depth its CoC in pixels of
// this image's height. Returns linear, premultiplied RGBA, colour unclamped (HDR-capable).
Image renderHfr(const DeepImage& image, const ThinLens& lens, const HfrOptions& options = {},
                HfrStats* stats = nullptr);

}  // namespace deepimage
