#include "lfb/LinkedPagesLfb.h"

#include <thread>

#include "deepimage/Error.h"
#include "lfb/LayoutMemory.h"

namespace deepimage::lfb {

LinkedPagesLfb::LinkedPagesLfb(const LfbOptions& options)
    : LfbBase(options), mPageSize(options.pageSize) {
  if (mPageSize < 1 || mPageSize > 64)
    throw Error("linked pages: page size must be between 1 and 64, not " +
                std::to_string(mPageSize));
}

void LinkedPagesLfb::allocate(uint64_t pages) {
  if (pages >= kNull)
    throw Error("linked-pages LFB: " + std::to_string(pages) + " pages do not fit 32 bits");
  checkBudget(layoutBytes({.layout = layout(),
                           .pixels = pixelCount(),
                           .pageSize = mPageSize,
                           .capacity = pages,
                           .normalSlots = mGeometry ? uint64_t(pages) * mPageSize : 0},
                          MemorySide::Cpu),
              std::to_string(pages) + " pages of " + std::to_string(mPageSize) + " fragments");
  mNext.resize(pages);
  mData.resize(pages * mPageSize);
  if (mGeometry) mNormals.resize(pages * mPageSize);
  mCapacityPages = pages;
}

void LinkedPagesLfb::zeroTables() {
  if (mCapacityPages == 0 || (mGeometry && mNormals.size() < mCapacityPages * mPageSize)) {
    // Pages run part empty: a pixel with n fragments takes ceil(n / pageSize) pages.
    const uint64_t fragments =
        mOptions.predictedFragments ? mOptions.predictedFragments : uint64_t(pixelCount()) * 8;
    allocate(std::max<uint64_t>(fragments / mPageSize + pixelCount() / 4, 1));
  }
  const size_t pixels = pixelCount();
  mHeads.resize(pixels);
  mCounts.resize(pixels);
  mSemaphores.resize(pixels);
  mHeads.fill(kNull);
  mCounts.fill(0);
  mSemaphores.fill(0);
  mPageCounter.store(0);
  mUsed = 0;
}

// Each fragment (and with kNormals its normal, in the same slot of mNormals) into its pixel's
// current page, linking a new page when that one is full.
template <bool kNormals>
void LinkedPagesLfb::store(std::span<const PixelFragment> batch, const uint32_t* normals) {
  for (size_t k = 0; k < batch.size(); ++k) {
    const PixelFragment& pf = batch[k];
    const size_t p = pf.pixel;
    auto semaphore = mSemaphores.atomic(p);
    while (semaphore.exchange(1, std::memory_order_acquire) != 0) std::this_thread::yield();
    const uint32_t n = mCounts[p];
    const uint32_t slot = n % mPageSize;
    if (slot == 0) {
      // This writer holds the semaphore, so it alone links the pixel's next page.
      const uint64_t page = mPageCounter.fetch_add(1, std::memory_order_relaxed);
      if (page < mCapacityPages) {
        mNext[page] = mHeads[p];
        mHeads[p] = uint32_t(page);
      } else {
        mHeads[p] = kNull;  // out of pages: this frame will be rendered again
      }
    }
    if (mHeads[p] != kNull) {
      const size_t at = size_t(mHeads[p]) * mPageSize + slot;
      mData[at] = pf.fragment;
      if constexpr (kNormals) mNormals[at] = normals[k];
    }
    mCounts[p] = n + 1;
    semaphore.store(0, std::memory_order_release);
  }
}

void LinkedPagesLfb::capture(int, std::span<const PixelFragment> batch) {
  store<false>(batch, nullptr);
}

void LinkedPagesLfb::captureGeometry(int, std::span<const PixelFragment> batch,
                                     std::span<const uint32_t> normals) {
  store<true>(batch, normals.data());
}

void LinkedPagesLfb::loadNormals(size_t pixel, std::vector<uint32_t>& out) const {
  uint32_t remaining = mCounts[pixel];
  uint32_t inPage = remaining % mPageSize ? remaining % mPageSize : mPageSize;
  for (uint32_t pg = mHeads[pixel]; pg != kNull && remaining; pg = mNext[pg]) {
    const uint32_t* n = mNormals.data() + size_t(pg) * mPageSize;
    out.insert(out.end(), n, n + inPage);
    remaining -= inPage;
    inPage = mPageSize;
  }
}

bool LinkedPagesLfb::needsRerender() {
  const uint64_t needed = mPageCounter.load();
  if (needed <= mCapacityPages) return false;
  allocate(needed);  // every page start counted, including those that did not fit
  return true;
}

void LinkedPagesLfb::finishCapture(LfbStats& stats) {
  mUsed = sumCounts(mCounts.data(), pixelCount());
  stats.fragments = mUsed;
  stats.allocatedFragments = mCapacityPages * mPageSize;
}

void LinkedPagesLfb::load(size_t pixel, std::vector<Fragment>& out) const {
  // The head page is the newest and may be part full; older pages are full.
  uint32_t remaining = mCounts[pixel];
  uint32_t inPage = remaining % mPageSize ? remaining % mPageSize : mPageSize;
  for (uint32_t pg = mHeads[pixel]; pg != kNull && remaining; pg = mNext[pg]) {
    const Fragment* f = page(pg);
    out.insert(out.end(), f, f + inPage);
    remaining -= inPage;
    inPage = mPageSize;
  }
}

LayoutSizes LinkedPagesLfb::layoutSizes() const {
  return {.layout = layout(),
          .pixels = pixelCount(),
          .stored = mUsed,
          .pageSize = mPageSize,
          .capacity = mCapacityPages,
          .pagesUsed = std::min<uint64_t>(mPageCounter.load(), mCapacityPages),
          .normalSlots = mGeometry ? uint64_t(mCapacityPages) * mPageSize : 0};
}

uint32_t LinkedPagesLfb::loadKeys(size_t pixel, uint64_t* out, uint32_t capacity) const {
  const uint32_t total = mCounts[pixel];
  uint32_t remaining = total, written = 0;
  uint32_t inPage = remaining % mPageSize ? remaining % mPageSize : mPageSize;
  for (uint32_t pg = mHeads[pixel]; pg != kNull && remaining; pg = mNext[pg]) {
    const Fragment* f = page(pg);
    for (uint32_t i = 0; i < inPage && written < capacity; ++i) out[written++] = asKey(f[i]);
    remaining -= inPage;
    inPage = mPageSize;
  }
  return total;
}

}  // namespace deepimage::lfb
