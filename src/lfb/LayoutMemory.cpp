#include "lfb/LayoutMemory.h"

#include "lfb/TilesIndex.h"

namespace deepimage::lfb {
namespace {

constexpr uint64_t kWord = sizeof(uint32_t);  // a count, pointer, offset, lock or semaphore

}  // namespace

std::vector<MemoryPart> layoutMemory(const LayoutSizes& s, MemorySide side) {
  const uint64_t f = s.fragmentBytes, pixels = s.pixels;
  std::vector<MemoryPart> m;
  auto add = [&m](const char* part, uint64_t bytes) { m.push_back({part, bytes}); };
  // A table only the GPU keeps.
  auto gpu = [&](const char* part, uint64_t bytes) {
    if (side == MemorySide::Gpu) add(part, bytes);
  };
  switch (s.layout) {
    case LfbLayout::BruteForce:
      add("fragment data", s.stored * f);
      add("unused layers", (pixels * s.layers - s.stored) * f);
      add("counts", pixels * kWord);
      gpu("locks", pixels * kWord);
      break;
    case LfbLayout::LinkedLists:
      add("fragment data", s.stored * f);
      add("next pointers", s.stored * kWord);
      add("head pointers", pixels * kWord);
      gpu("counts", pixels * kWord);
      add("unused allocation", (s.capacity - s.stored) * (f + kWord));
      break;
    case LfbLayout::LinkedPages:
      add("fragment data", s.stored * f);
      add("page padding", (s.pagesUsed * s.pageSize - s.stored) * f);
      add("next pointers", s.pagesUsed * kWord);
      add("head pointers", pixels * kWord);
      add("counts", pixels * kWord);
      add("semaphores", pixels * kWord);
      add("unused allocation", (s.capacity - s.pagesUsed) * (s.pageSize * f + kWord));
      break;
    case LfbLayout::Linearized:
      add("fragment data", s.stored * f);
      add("offsets", pixels * kWord);
      gpu("scan total", kWord);  // the GPU's exclusive scan keeps one entry past the last pixel
      gpu("counts", pixels * kWord);
      break;
    case LfbLayout::Coalesced:
      add("fragment data", s.stored * f);
      add("block padding", (s.slots - s.stored) * f);
      add("counts", s.countSlots * kWord);
      add("block offsets", s.countSlots / kBlockPixels * kWord);
      gpu("scan total", kWord);
      break;
  }
  if (s.normalSlots) add("normals", s.normalSlots * kWord);
  return m;
}

uint64_t layoutBytes(const LayoutSizes& sizes, MemorySide side) {
  uint64_t sum = 0;
  for (const MemoryPart& p : layoutMemory(sizes, side)) sum += p.bytes;
  return sum;
}

uint64_t coalescedCountSlots(int width, int height) {
  const TiledViewport tiled(width, height);
  return (tiled.pixels() + kBlockPixels - 1) / kBlockPixels * kBlockPixels;
}

}  // namespace deepimage::lfb
