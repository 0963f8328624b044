#include "deepimage/ReferenceResolve.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <vector>

#include "deepimage/Composite.h"

namespace deepimage {

struct DeepImageCapture::Impl {
  int width = 0;
  int height = 0;
  // Each tile is rasterized by one thread, so each pixel's fragments all land in one of these
  // vectors, in primitive order.
  tbb::enumerable_thread_specific<std::vector<PixelFragment>> perThread;
};

DeepImageCapture::DeepImageCapture() : mImpl(std::make_unique<Impl>()) {}
DeepImageCapture::~DeepImageCapture() = default;

void DeepImageCapture::beginPass(int, int width, int height) {
  mImpl->width = width;
  mImpl->height = height;
  mImpl->perThread.clear();
}

void DeepImageCapture::capture(int, std::span<const PixelFragment> batch) {
  auto& local = mImpl->perThread.local();
  local.insert(local.end(), batch.begin(), batch.end());
}

DeepImage DeepImageCapture::finish() {
  const size_t pixels = size_t(mImpl->width) * size_t(mImpl->height);
  std::vector<uint64_t> offsets(pixels + 1, 0);
  for (const auto& list : mImpl->perThread)
    for (const PixelFragment& f : list) ++offsets[f.pixel + 1];
  for (size_t p = 0; p < pixels; ++p) offsets[p + 1] += offsets[p];
  std::vector<Fragment> fragments(offsets.back());
  std::vector<uint64_t> cursor(offsets.begin(), offsets.end() - 1);
  for (auto& list : mImpl->perThread) {
    for (const PixelFragment& f : list) fragments[cursor[f.pixel]++] = f.fragment;
    std::vector<PixelFragment>().swap(list);
  }
  mImpl->perThread.clear();
  return DeepImage(mImpl->width, mImpl->height, std::move(offsets), std::move(fragments));
}

Image referenceResolve(const DeepImage& image, glm::vec4 background) {
  Image out(image.width(), image.height());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, image.pixelCount(), 4096), [&](auto range) {
    std::vector<Fragment> list;
    for (size_t p = range.begin(); p != range.end(); ++p) {
      const auto pixel = image.pixel(p);
      list.assign(pixel.begin(), pixel.end());
      std::sort(list.begin(), list.end(),
                [](const Fragment& a, const Fragment& b) { return a.key() < b.key(); });
      out.pixels[p] = compositeOver(list, background);
    }
  });
  return out;
}

}  // namespace deepimage
