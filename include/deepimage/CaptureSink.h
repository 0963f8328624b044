#pragma once
// Where the rasterizer delivers fragments: the interface every LFB layout implements.
// A sink may ask for several render passes (the linearized LFBs count, then pack). A pass that
// only counts gets runs of covered pixels instead of shaded fragments.
//
// Delivery is concurrent, in batches, with two guarantees a sink may build on:
// - for any one pixel, fragments arrive in primitive order;
// - within a pass, all of a pixel's fragments come from one thread (the rasterizer gives each
//   screen tile to one thread at a time), so per-pixel state needs no atomic read-modify-write.
//   Anything shared between pixels (a global counter, a page pool) still does.
#include <cstdint>
#include <iterator>
#include <span>

#include "deepimage/Fragment.h"

namespace deepimage {

// `length` covered pixels of one row, the first at pixel index `first` (y * width + x).
struct PixelRun {
  uint32_t first;
  uint32_t length;
};

class CaptureSink {
 public:
  virtual ~CaptureSink() = default;

  virtual int passCount() const { return 1; }
  // A counting pass is not shaded: its fragments arrive as runs, through countRuns().
  virtual bool passCountsOnly(int /*pass*/) const { return false; }
  virtual void beginPass(int /*pass*/, int /*width*/, int /*height*/) {}
  virtual void capture(int pass, std::span<const PixelFragment> batch) = 0;
  // Geometry capture: a sink that keeps each fragment's eye-space normal says so, and the
  // rasterizer then delivers the shaded passes here instead, normals[i] (Octahedral.h) beside
  // batch[i]. Off (the default), the rasterizer computes no normals at all.
  virtual bool capturesGeometry() const { return false; }
  virtual void captureGeometry(int pass, std::span<const PixelFragment> batch,
                               std::span<const uint32_t> /*normals*/) {
    capture(pass, batch);
  }
  // A sink with counting passes overrides this; the default hands each pixel of each run to
  // capture() as a fragment with neither colour nor depth.
  // (Inline, so that CaptureSink has no key function and links wherever a sink is defined.)
  virtual void countRuns(int pass, std::span<const PixelRun> runs) {
    PixelFragment batch[256];
    size_t size = 0;
    for (const PixelRun& run : runs)
      for (uint32_t i = 0; i < run.length; ++i) {
        batch[size++] = PixelFragment{run.first + i, Fragment{}};
        if (size == std::size(batch)) {
          capture(pass, std::span<const PixelFragment>(batch, size));
          size = 0;
        }
      }
    if (size) capture(pass, std::span<const PixelFragment>(batch, size));
  }
  virtual void endPass(int /*pass*/) {}
};

}  // namespace deepimage
