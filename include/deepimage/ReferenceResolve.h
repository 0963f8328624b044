#pragma once
// The exact reference: capture every fragment of every pixel, sort each pixel by the total
// order of Fragment::key with std::sort, composite with `over` back to front. Every faster
// technique is tested against this oracle, so it stays deliberately simple.
#include <glm/glm.hpp>
#include <memory>

#include "deepimage/CaptureSink.h"
#include "deepimage/DeepImage.h"
#include "deepimage/Image.h"

namespace deepimage {

// A sink that keeps every fragment, in primitive order per pixel, and builds a DeepImage.
class DeepImageCapture final : public CaptureSink {
 public:
  DeepImageCapture();
  ~DeepImageCapture() override;
  void beginPass(int pass, int width, int height) override;
  void capture(int pass, std::span<const PixelFragment> batch) override;
  // Packs what was captured; the sink is empty afterwards.
  DeepImage finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> mImpl;
};

// Sorts a copy of each pixel's list and composites it over the background.
Image referenceResolve(const DeepImage& image, glm::vec4 background);

}  // namespace deepimage
