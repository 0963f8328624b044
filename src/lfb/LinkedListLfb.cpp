#include "lfb/LinkedListLfb.h"

#include <utility>

#include "deepimage/Error.h"
#include "lfb/LayoutMemory.h"

namespace deepimage::lfb {

void LinkedListLfb::allocate(uint64_t nodes) {
  if (nodes >= kNull)
    throw Error("linked-lists LFB: " + std::to_string(nodes) +
                " fragments do not fit 32-bit node pointers");
  checkBudget(layoutBytes({.layout = layout(),
                           .pixels = pixelCount(),
                           .capacity = nodes,
                           .normalSlots = mGeometry ? nodes : 0},
                          MemorySide::Cpu),
              std::to_string(nodes) + " fragments");
  mNext.resize(nodes);
  mData.resize(nodes);
  if (mGeometry) mNormals.resize(nodes);
  mCapacity = nodes;
}

void LinkedListLfb::zeroTables() {
  if (mCapacity == 0 || (mGeometry && mNormals.size() < mCapacity)) {
    // The first frame has nothing to go on: predict, or guess 8 fragments per pixel.
    const uint64_t guess =
        mOptions.predictedFragments ? mOptions.predictedFragments : uint64_t(pixelCount()) * 8;
    allocate(std::max<uint64_t>(guess, 1));
  }
  mHeads.resize(pixelCount());
  mHeads.fill(kNull);
  mCounter.store(0);
  mUsed = 0;
}

void LinkedListLfb::capture(int, std::span<const PixelFragment> batch) {
  store<false>(batch, nullptr);
}

// capture() with each node's normal at the node's index.
void LinkedListLfb::captureGeometry(int, std::span<const PixelFragment> batch,
                                    std::span<const uint32_t> normals) {
  store<true>(batch, normals.data());
}

template <bool kNormals>
void LinkedListLfb::store(std::span<const PixelFragment> batch, const uint32_t* normals) {
  // One fetch_add per batch: the CPU counterpart of a GPU warp's coalesced counter increment.
  const uint64_t first = mCounter.fetch_add(batch.size(), std::memory_order_relaxed);
  if (first >= mCapacity) return;
  const size_t fit = size_t(std::min<uint64_t>(batch.size(), mCapacity - first));
  for (size_t i = 0; i < fit; ++i) {
    const uint32_t node = uint32_t(first + i);
    const PixelFragment& pf = batch[i];
    mData[node] = pf.fragment;
    if constexpr (kNormals) mNormals[node] = normals[i];
    // The thesis's atomicExchange; a pixel belongs to one thread per pass (CaptureSink.h).
    mNext[node] = std::exchange(mHeads[pf.pixel], node);
  }
}

void LinkedListLfb::loadNormals(size_t pixel, std::vector<uint32_t>& out) const {
  for (uint32_t node = mHeads[pixel]; node != kNull; node = mNext[node])
    out.push_back(mNormals[node]);
}

bool LinkedListLfb::needsRerender() {
  const uint64_t needed = mCounter.load();
  if (needed <= mCapacity) return false;
  allocate(needed);  // exact: the counter kept counting past the end
  return true;
}

void LinkedListLfb::finishCapture(LfbStats& stats) {
  mUsed = mCounter.load();
  stats.fragments = mUsed;
  stats.allocatedFragments = mCapacity;
}

uint32_t LinkedListLfb::count(size_t pixel) const {
  uint32_t n = 0;
  for (uint32_t node = mHeads[pixel]; node != kNull; node = mNext[node]) ++n;
  return n;
}

void LinkedListLfb::load(size_t pixel, std::vector<Fragment>& out) const {
  for (uint32_t node = mHeads[pixel]; node != kNull; node = mNext[node]) out.push_back(mData[node]);
}

LayoutSizes LinkedListLfb::layoutSizes() const {
  return {.layout = layout(),
          .pixels = pixelCount(),
          .stored = mUsed,
          .capacity = mCapacity,
          .normalSlots = mGeometry ? mCapacity : 0};
}

uint32_t LinkedListLfb::loadKeys(size_t pixel, uint64_t* out, uint32_t capacity) const {
  uint32_t n = 0;
  for (uint32_t node = mHeads[pixel]; node != kNull; node = mNext[node], ++n)
    if (n < capacity) out[n] = asKey(mData[node]);
  return n;
}

}  // namespace deepimage::lfb
