#pragma once
// Depth complexity: how many fragments each pixel holds (thesis Fig 3.9, 4.5, 4.6). Counted by
// a cheap sink that skips shading, or read from any deep image.
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "deepimage/CaptureSink.h"
#include "deepimage/DeepImage.h"
#include "deepimage/Image.h"

namespace deepimage {

class Lfb;

// Counts fragments per pixel; nothing is shaded.
class DepthComplexityCounter final : public CaptureSink {
 public:
  bool passCountsOnly(int) const override { return true; }
  void beginPass(int pass, int width, int height) override;
  void capture(int pass, std::span<const PixelFragment> batch) override;
  void countRuns(int pass, std::span<const PixelRun> runs) override;

  int width() const { return mWidth; }
  int height() const { return mHeight; }
  const std::vector<uint32_t>& counts() const { return mCounts; }

 private:
  int mWidth = 0;
  int mHeight = 0;
  std::vector<uint32_t> mCounts;
};

std::vector<uint32_t> pixelCounts(const DeepImage& image);
// The same of an LFB, as it holds its capture now.
std::vector<uint32_t> pixelCounts(const Lfb& lfb);
DepthComplexity summarizeDepthComplexity(std::span<const uint32_t> counts);

// histogram[n] = number of pixels holding exactly n fragments, n = 0 .. peak.
std::vector<uint64_t> depthHistogram(std::span<const uint32_t> counts);
// CSV "depth_complexity,pixels", one row per non-empty bin; written atomically.
void writeHistogramCsv(const std::filesystem::path& path, std::span<const uint64_t> histogram);

// False colour: black where empty, then a blue-green-yellow-red ramp up to `scale` fragments
// (the peak when 0); counts above the scale saturate to white.
Image depthComplexityImage(std::span<const uint32_t> counts, int width, int height,
                           uint32_t scale = 0);

}  // namespace deepimage
