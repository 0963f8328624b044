#include "lfb/LinearizedLfb.h"

#include <algorithm>
#include <cstring>

#include "deepimage/Error.h"
#include "lfb/LayoutMemory.h"
#include "lfb/PrefixSum.h"

namespace deepimage::lfb {

void LinearizedLfb::zeroTables() {
  mOffsets.resize(pixelCount());
  mOffsets.fill(0);
  mTotal = 0;
}

// A pixel belongs to one thread per pass (CaptureSink.h), so its offset needs no atomic.
void LinearizedLfb::capture(int pass, std::span<const PixelFragment> batch) {
  if (pass == 0) {
    uint32_t* offsets = mOffsets.data();
    for (const PixelFragment& pf : batch) ++offsets[pf.pixel];
    return;
  }
  store<false>(batch, nullptr);
}

// capture() with each fragment's normal at its fragment's index.
void LinearizedLfb::captureGeometry(int pass, std::span<const PixelFragment> batch,
                                    std::span<const uint32_t> normals) {
  if (pass == 0) return capture(pass, batch);
  store<true>(batch, normals.data());
}

template <bool kNormals>
void LinearizedLfb::store(std::span<const PixelFragment> batch, const uint32_t* normals) {
  uint32_t* offsets = mOffsets.data();
  Fragment* data = mData.data();
  // Each pixel's list is written a fragment at a time, one triangle after another, so most
  // stores open a cache line that was last used a frame ago: ask for it well before.
  constexpr size_t kAhead = 48;
  const size_t n = batch.size();
  for (size_t i = 0; i < std::min(n, kAhead); ++i)
    __builtin_prefetch(data + offsets[batch[i].pixel], 1);
  for (size_t i = 0; i < n; ++i) {
    if (i + kAhead < n) __builtin_prefetch(data + offsets[batch[i + kAhead].pixel], 1);
    const uint32_t slot = offsets[batch[i].pixel]++;
    data[slot] = batch[i].fragment;
    if constexpr (kNormals) mNormals[slot] = normals[i];
  }
}

void LinearizedLfb::loadNormals(size_t pixel, std::vector<uint32_t>& out) const {
  out.insert(out.end(), mNormals.data() + begin(pixel), mNormals.data() + end(pixel));
}

void LinearizedLfb::countRuns(int, std::span<const PixelRun> runs) {
  uint32_t* offsets = mOffsets.data();
  for (const PixelRun& run : runs)
    for (uint32_t i = 0; i < run.length; ++i) ++offsets[run.first + i];
}

void LinearizedLfb::afterPass(int pass) {
  if (pass != 0) return;
  auto start = Clock::now();
  mTotal = exclusivePrefixSum(mOffsets.data(), mOffsets.size());
  addStage("prefix sums", msSince(start));
  start = Clock::now();
  checkBudget(layoutBytes({.layout = layout(),
                           .pixels = pixelCount(),
                           .stored = mTotal,
                           .normalSlots = mGeometry ? mTotal : 0},
                          MemorySide::Cpu),
              std::to_string(mTotal) + " fragments");
  mData.resize(mTotal);
  if (mGeometry) mNormals.resize(mTotal);
  addStage("allocate", msSince(start));
}

void LinearizedLfb::finishCapture(LfbStats& stats) {
  // Both passes rasterize the same fragments, so packing must end exactly where the next list
  // begins; anything else would be a rasterizer bug worth stopping for.
  if (pixelCount() && mOffsets[pixelCount() - 1] != mTotal)
    throw Error("linearized LFB: pack pass wrote " + std::to_string(mOffsets[pixelCount() - 1]) +
                " fragments after counting " + std::to_string(mTotal));
  stats.fragments = mTotal;
  stats.allocatedFragments = mTotal;
}

void LinearizedLfb::load(size_t pixel, std::vector<Fragment>& out) const {
  out.insert(out.end(), mData.data() + begin(pixel), mData.data() + end(pixel));
}

LayoutSizes LinearizedLfb::layoutSizes() const {
  return {.layout = layout(),
          .pixels = pixelCount(),
          .stored = mTotal,
          .normalSlots = mGeometry ? mTotal : 0};
}

uint32_t LinearizedLfb::loadKeys(size_t pixel, uint64_t* out, uint32_t capacity) const {
  const uint32_t n = count(pixel);
  std::memcpy(out, mData.data() + begin(pixel), sizeof(uint64_t) * std::min(n, capacity));
  return n;
}

}  // namespace deepimage::lfb
