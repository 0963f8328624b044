#include "deepimage/DeepImage.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdint>

#include "deepimage/DepthComplexity.h"
#include "deepimage/Error.h"

namespace deepimage {

DeepImage::DeepImage(int width, int height, std::vector<uint64_t> offsets,
                     std::vector<Fragment> fragments)
    : mOffsets(std::move(offsets)), mFragments(std::move(fragments)) {
  if (width < 0 || height < 0) throw Error("DeepImage: negative size");
  mDataWindow = mDisplayWindow = PixelWindow::ofSize(width, height);
  checkOffsets();
}

DeepImage::DeepImage(PixelWindow dataWindow, PixelWindow displayWindow,
                     std::vector<uint64_t> offsets, std::vector<Fragment> fragments)
    : mDataWindow(dataWindow),
      mDisplayWindow(displayWindow),
      mOffsets(std::move(offsets)),
      mFragments(std::move(fragments)) {
  if (dataWindow.empty() || dataWindow.width64() > INT32_MAX || dataWindow.height64() > INT32_MAX ||
      displayWindow.empty())
    throw Error("DeepImage: empty or oversized window");
  checkOffsets();
}

void DeepImage::checkOffsets() const {
  if (mOffsets.size() != pixelCount() + 1 || mOffsets.front() != 0 ||
      mOffsets.back() != mFragments.size())
    throw Error("DeepImage: offsets do not match the size and fragment count");
}

void DeepImage::sortPixels() {
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pixelCount(), 4096), [&](auto range) {
    for (size_t p = range.begin(); p != range.end(); ++p) {
      auto list = pixel(p);
      std::sort(list.begin(), list.end(),
                [](const Fragment& a, const Fragment& b) { return a.key() < b.key(); });
    }
  });
}

void DeepImage::sortPixels(std::span<uint32_t> beside) {
  if (beside.size() != mFragments.size())
    throw Error("sortPixels: " + std::to_string(beside.size()) + " values beside " +
                std::to_string(mFragments.size()) + " fragments");
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pixelCount(), 1024), [&](auto range) {
    std::vector<std::pair<uint64_t, uint32_t>> list;
    for (size_t p = range.begin(); p != range.end(); ++p) {
      const std::span<Fragment> f = pixel(p);
      if (f.size() < 2) continue;
      uint32_t* b = beside.data() + mOffsets[p];
      list.resize(f.size());
      for (size_t i = 0; i < f.size(); ++i) list[i] = {f[i].key(), b[i]};
      std::sort(list.begin(), list.end());
      for (size_t i = 0; i < f.size(); ++i) {
        f[i] = Fragment::fromKey(list[i].first);
        b[i] = list[i].second;
      }
    }
  });
}

DepthComplexity DeepImage::depthComplexity() const {
  return summarizeDepthComplexity(pixelCounts(*this));
}

}  // namespace deepimage
