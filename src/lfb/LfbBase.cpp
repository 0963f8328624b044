#include "lfb/LfbBase.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <cstdio>

#include "deepimage/Error.h"

namespace deepimage::lfb {

std::string formatBytes(uint64_t bytes) {
  char buf[32];
  if (bytes >= (uint64_t(1) << 30))
    std::snprintf(buf, sizeof buf, "%.2f GiB", double(bytes) / double(1 << 30));
  else if (bytes >= (uint64_t(1) << 20))
    std::snprintf(buf, sizeof buf, "%.1f MiB", double(bytes) / double(1 << 20));
  else if (bytes >= 1024)  // small budgets (--max-memory 1K) in their own unit, not "0.0 MiB"
    std::snprintf(buf, sizeof buf, "%.1f KiB", double(bytes) / 1024.0);
  else
    std::snprintf(buf, sizeof buf, "%llu bytes", static_cast<unsigned long long>(bytes));
  return buf;
}

void LfbBase::prepare(int width, int height, std::vector<StageTime>& stages) {
  mWidth = width;
  mHeight = height;
  mStages = &stages;
  const auto start = Clock::now();
  zeroTables();
  addStage("zero tables", msSince(start));
}

void LfbBase::beginPass(int pass, int width, int height) {
  if (width != mWidth || height != mHeight)
    throw Error("LFB prepared for " + std::to_string(mWidth) + "x" + std::to_string(mHeight) +
                " but rendered at " + std::to_string(width) + "x" + std::to_string(height));
  if (!mStages) mStages = &mScratchStages;
  (void)pass;
  mPassStart = Clock::now();
}

void LfbBase::endPass(int pass) {
  addStage(passName(pass), msSince(mPassStart));
  afterPass(pass);
}

std::vector<MemoryPart> LfbBase::memoryFor(uint32_t fragmentBytes) const {
  LayoutSizes sizes = layoutSizes();
  sizes.fragmentBytes = fragmentBytes;
  return layoutMemory(sizes, MemorySide::Cpu);
}

void LfbBase::checkBudget(uint64_t bytes, const std::string& what) const {
  if (mOptions.maxMemoryBytes && bytes > mOptions.maxMemoryBytes)
    throw Error(std::string(toString(layout())) + " LFB needs " + formatBytes(bytes) + " for " +
                what + ", over the memory budget of " + formatBytes(mOptions.maxMemoryBytes) +
                " (--max-memory)");
}

uint64_t LfbBase::sumCounts(const uint32_t* counts, size_t n) const {
  return tbb::parallel_reduce(
      tbb::blocked_range<size_t>(0, n, 1 << 16), uint64_t(0),
      [counts](auto r, uint64_t s) {
        for (size_t i = r.begin(); i != r.end(); ++i) s += counts[i];
        return s;
      },
      [](uint64_t a, uint64_t b) { return a + b; });
}

}  // namespace deepimage::lfb
