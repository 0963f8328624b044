#pragma once
// What the five layouts share: their options, the memory budget, and stage timing. Pass
// times are recorded here from beginPass/endPass so each layout names its own passes.
#include <string>
#include <vector>

#include "deepimage/Lfb.h"
#include "util/Timing.h"
#include "lfb/LayoutMemory.h"

namespace deepimage::lfb {

using util::Clock;
using util::msSince;

std::string formatBytes(uint64_t bytes);

class LfbBase : public Lfb {
 public:
  explicit LfbBase(const LfbOptions& options) : mOptions(options) {}

  void prepare(int width, int height, std::vector<StageTime>& stages) override;
  void beginPass(int pass, int width, int height) override;
  void endPass(int pass) override;
  // The layout's parts from its sizes (LayoutMemory.h), as the GL backend reports them too.
  std::vector<MemoryPart> memoryFor(uint32_t fragmentBytes) const final;

 protected:
  // Zeroes the tables for a new frame (the "zero tables" stage).
  virtual void zeroTables() = 0;
  // Work between a pass and the next (prefix sums, allocation); records its own stages.
  virtual void afterPass(int /*pass*/) {}
  // The frame's sizes, for its memory table.
  virtual LayoutSizes layoutSizes() const = 0;
  virtual const char* passName(int pass) const { return pass == 0 ? "main render" : "render"; }

  void addStage(std::string name, double ms) { mStages->push_back({std::move(name), ms}); }
  // Throws Error when allocating `bytes` in all would break the budget.
  void checkBudget(uint64_t bytes, const std::string& what) const;
  uint64_t sumCounts(const uint32_t* counts, size_t n) const;

  LfbOptions mOptions;
  std::vector<StageTime>* mStages = nullptr;

 private:
  Clock::time_point mPassStart;
  std::vector<StageTime> mScratchStages;
};

}  // namespace deepimage::lfb
