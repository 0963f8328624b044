#include "deepimage/Lfb.h"

#include <tbb/parallel_for.h>

#include <numeric>

#include "deepimage/Error.h"
#include "lfb/BruteForceLfb.h"
#include "lfb/CoalescedLfb.h"
#include "lfb/LinearizedLfb.h"
#include "lfb/LinkedListLfb.h"
#include "lfb/LinkedPagesLfb.h"

namespace deepimage {

const char* toString(LfbLayout layout) {
  switch (layout) {
    case LfbLayout::BruteForce: return "brute-force";
    case LfbLayout::LinkedLists: return "linked-lists";
    case LfbLayout::LinkedPages: return "linked-pages";
    case LfbLayout::Linearized: return "linearized";
    case LfbLayout::Coalesced: return "coalesced";
  }
  return "?";
}

LfbLayout parseLfbLayout(const std::string& name) {
  struct Alias {
    const char* name;
    LfbLayout layout;
  };
  static constexpr Alias kAliases[] = {{"bf", LfbLayout::BruteForce},
                                       {"ll", LfbLayout::LinkedLists},
                                       {"lp", LfbLayout::LinkedPages},
                                       {"l", LfbLayout::Linearized},
                                       {"cl", LfbLayout::Coalesced}};
  for (LfbLayout l : kAllLfbLayouts)
    if (name == toString(l)) return l;
  for (const Alias& a : kAliases)
    if (name == a.name) return a.layout;
  throw Error("unknown LFB layout '" + name +
              "' (brute-force, linked-lists, linked-pages, linearized, coalesced)");
}

uint64_t LfbStats::memoryBytes() const {
  uint64_t sum = 0;
  for (const MemoryPart& m : memory) sum += m.bytes;
  return sum;
}

double LfbStats::totalMs() const {
  double sum = 0.0;
  for (const StageTime& s : stages) sum += s.ms;
  return sum;
}

std::unique_ptr<Lfb> makeLfb(LfbLayout layout, const LfbOptions& options) {
  switch (layout) {
    case LfbLayout::BruteForce: return std::make_unique<lfb::BruteForceLfb>(options);
    case LfbLayout::LinkedLists: return std::make_unique<lfb::LinkedListLfb>(options);
    case LfbLayout::LinkedPages: return std::make_unique<lfb::LinkedPagesLfb>(options);
    case LfbLayout::Linearized: return std::make_unique<lfb::LinearizedLfb>(options);
    case LfbLayout::Coalesced: return std::make_unique<lfb::CoalescedLfb>(options);
  }
  throw Error("unknown LFB layout");
}

DeepImage Lfb::toDeepImage() const {
  const size_t pixels = pixelCount();
  std::vector<uint64_t> offsets(pixels + 1, 0);
  tbb::parallel_for(size_t(0), pixels, [&](size_t p) { offsets[p + 1] = count(p); });
  std::partial_sum(offsets.begin(), offsets.end(), offsets.begin());
  std::vector<Fragment> fragments(offsets.back());
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pixels, 1024), [&](auto r) {
    std::vector<Fragment> list;
    for (size_t p = r.begin(); p != r.end(); ++p) {
      list.clear();
      load(p, list);
      std::copy(list.begin(), list.end(), fragments.begin() + std::ptrdiff_t(offsets[p]));
    }
  });
  return DeepImage(mWidth, mHeight, std::move(offsets), std::move(fragments));
}

DeepImage Lfb::toDeepImage(std::vector<uint32_t>& normals) const {
  if (!mGeometry) throw Error("this LFB captured no geometry (setGeometryCapture)");
  DeepImage image = toDeepImage();
  normals.assign(image.fragmentCount(), 0);
  const std::vector<uint64_t>& offsets = image.offsets();
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pixelCount(), 1024), [&](auto r) {
    std::vector<uint32_t> list;
    for (size_t p = r.begin(); p != r.end(); ++p) {
      list.clear();
      loadNormals(p, list);
      if (list.size() != offsets[p + 1] - offsets[p])
        throw Error("LFB: a pixel's normals and fragments differ in number");
      std::copy(list.begin(), list.end(), normals.begin() + std::ptrdiff_t(offsets[p]));
    }
  });
  return image;
}

LfbStats captureLfb(Lfb& lfb, const Scene& scene, const View& view, const RasterOptions& raster) {
  LfbStats stats;
  stats.layout = lfb.layout();
  double wasted = 0.0;
  for (;;) {
    std::vector<StageTime> stages;
    lfb.prepare(raster.width, raster.height, stages);
    stats.raster = rasterize(scene, view, raster, lfb);
    // Geometry set-up happens once per render, after zeroing the tables.
    stages.insert(stages.begin() + 1, stats.raster.stages.front());
    if (!lfb.needsRerender()) {
      stats.stages = std::move(stages);
      break;
    }
    ++stats.rerenders;
    for (const StageTime& s : stages) wasted += s.ms;
  }
  if (stats.rerenders)
    stats.stages.insert(stats.stages.begin(), {"short-allocation renders", wasted});
  lfb.finishCapture(stats);
  stats.memory = lfb.memory();
  return stats;
}

}  // namespace deepimage
