#pragma once
// Where the rasterizer delivers fragments: the interface every LFB layout implements.
// A sink may ask for several render passes (the linearized LFBs count, then pack) and may skip
// shading in a pass that only counts. capture() is called concurrently from worker threads, in
// batches; within a batch, and for any one pixel, fragments arrive in primitive order.
#include <span>

#include "deepimage/Fragment.h"

namespace deepimage {

class CaptureSink {
 public:
  virtual ~CaptureSink() = default;

  virtual int passCount() const { return 1; }
  // A pass that only counts gets fragments with depth but no colour (rgba = 0).
  virtual bool passNeedsShading(int /*pass*/) const { return true; }
  virtual void beginPass(int /*pass*/, int /*width*/, int /*height*/) {}
  virtual void capture(int pass, std::span<const PixelFragment> batch) = 0;
  virtual void endPass(int /*pass*/) {}
};

}  // namespace deepimage
