#include "lfb/CoalescedLfb.h"

#include <tbb/parallel_for.h>

#include <algorithm>

#include "deepimage/Error.h"
#include "lfb/LayoutMemory.h"
#include "lfb/PrefixSum.h"

namespace deepimage::lfb {

void CoalescedLfb::zeroTables() {
  mViewport = TiledViewport(mWidth, mHeight);
  const uint64_t slots = coalescedCountSlots(mWidth, mHeight);
  mCounts.resize(slots);
  mCounts.fill(0);
  mBlockOffsets.resize(slots / kBlockPixels);
  mTotal = mSlots = 0;
}

// A pixel belongs to one thread per pass (CaptureSink.h), so its count needs no atomic.
void CoalescedLfb::capture(int pass, std::span<const PixelFragment> batch) {
  store<false>(pass, batch, nullptr);
}

// capture() with each fragment's normal at its fragment's index.
void CoalescedLfb::captureGeometry(int pass, std::span<const PixelFragment> batch,
                                   std::span<const uint32_t> normals) {
  store<true>(pass, batch, normals.data());
}

template <bool kNormals>
void CoalescedLfb::store(int pass, std::span<const PixelFragment> batch, const uint32_t* normals) {
  const uint32_t width = uint32_t(mWidth);
  uint32_t* counts = mCounts.data();
  for (size_t k = 0; k < batch.size(); ++k) {
    const PixelFragment& pf = batch[k];
    const uint32_t q = tilesIndex(mViewport, pf.pixel % width, pf.pixel / width);
    const uint32_t i = counts[q]++;
    if (pass != 1) continue;
    const uint64_t at = base(q) + uint64_t(i) * kBlockPixels;
    mData[at] = pf.fragment;
    if constexpr (kNormals) mNormals[at] = normals[k];
  }
}

void CoalescedLfb::loadNormals(size_t pixel, std::vector<uint32_t>& out) const {
  const uint32_t q = tiled(pixel);
  const uint32_t* n = mNormals.data() + base(q);
  for (uint32_t i = 0, c = mCounts[q]; i < c; ++i) out.push_back(n[size_t(i) * kBlockPixels]);
}

void CoalescedLfb::countRuns(int, std::span<const PixelRun> runs) {
  const uint32_t width = uint32_t(mWidth);
  uint32_t* counts = mCounts.data();
  for (const PixelRun& run : runs) {
    const uint32_t x = run.first % width, y = run.first / width;
    for (uint32_t i = 0; i < run.length; ++i) ++counts[tilesIndex(mViewport, x + i, y)];
  }
}

void CoalescedLfb::afterPass(int pass) {
  if (pass != 0) return;
  auto start = Clock::now();
  const size_t blocks = mBlockOffsets.size();
  // Algorithm 3: the longest list of each block of 32 (a max-reduction), then a prefix scan.
  tbb::parallel_for(tbb::blocked_range<size_t>(0, blocks, 4096), [&](auto r) {
    for (size_t b = r.begin(); b != r.end(); ++b) {
      const uint32_t* c = mCounts.data() + b * kBlockPixels;
      mBlockOffsets[b] = *std::max_element(c, c + kBlockPixels);
    }
  });
  mTotal = sumCounts(mCounts.data(), mCounts.size());
  const uint64_t rows = exclusivePrefixSum(mBlockOffsets.data(), blocks);
  mSlots = rows * kBlockPixels;
  // The pack pass counts again from zero; the counts end where they were.
  mCounts.fill(0);
  addStage("block max + prefix scan", msSince(start));
  start = Clock::now();
  checkBudget(layoutBytes({.layout = layout(),
                           .pixels = pixelCount(),
                           .stored = mTotal,
                           .countSlots = mCounts.size(),
                           .slots = mSlots,
                           .normalSlots = mGeometry ? mSlots : 0},
                          MemorySide::Cpu),
              std::to_string(mTotal) + " fragments padded to " + std::to_string(mSlots));
  mData.resize(mSlots);
  if (mGeometry) mNormals.resize(mSlots);
  addStage("allocate", msSince(start));
}

void CoalescedLfb::finishCapture(LfbStats& stats) {
  if (sumCounts(mCounts.data(), mCounts.size()) != mTotal)
    throw Error("coalesced LFB: pack pass and count pass disagree");
  stats.fragments = mTotal;
  stats.allocatedFragments = mSlots;
}

void CoalescedLfb::load(size_t pixel, std::vector<Fragment>& out) const {
  const uint32_t q = tiled(pixel);
  const Fragment* f = mData.data() + base(q);
  for (uint32_t i = 0, n = mCounts[q]; i < n; ++i) out.push_back(f[size_t(i) * kBlockPixels]);
}

LayoutSizes CoalescedLfb::layoutSizes() const {
  return {.layout = layout(),
          .pixels = pixelCount(),
          .stored = mTotal,
          .countSlots = mCounts.size(),
          .slots = mSlots,
          .normalSlots = mGeometry ? mSlots : 0};
}

uint32_t CoalescedLfb::loadKeys(size_t pixel, uint64_t* out, uint32_t capacity) const {
  const uint32_t q = tiled(pixel);
  const uint32_t n = mCounts[q];
  const Fragment* f = mData.data() + base(q);
  for (uint32_t i = 0, m = std::min(n, capacity); i < m; ++i)
    out[i] = asKey(f[size_t(i) * kBlockPixels]);
  return n;
}

}  // namespace deepimage::lfb
