#pragma once
// `over` compositing of many pixels at once, one pixel per SIMD lane (Highway, the target
// chosen at run time). A pixel's blend is a chain of dependent steps, each waiting for the
// last (a multiply and an add, about 6 cycles), so one pixel at a time leaves most of a core
// idle; sixteen chains side by side fill it. Each lane does overStep's operations in its order
// (no FMA contraction), so every pixel's colour is the bits overStep gives.
//
// add() copies each fragment's colour word into rows of the batch, one row (a cache line) per
// blend step with the sixteen lanes side by side, so the vector blend loads a step's words at
// once and decodes them there: the sRGB table by gathers, alpha by a conversion (the same
// floats unpackSrgb8Alpha8 gives). Decoding in add() took four scalar loads and four stores a
// fragment, 18% of RBS-G's atrium resolve.
#include <cstdint>
#include <glm/glm.hpp>
#include <memory>

#include "deepimage/Srgb.h"

namespace deepimage::resolve {

class CompositeBatch {
 public:
  static constexpr int kCapacity = 16;
  // Longer lists are blended as add() sees them, one fragment after another: the batch's rows
  // (64 bytes a step) stay within the caches.
  static constexpr uint32_t kMaxSteps = 2048;

  // The rows are the thread's, kept from one batch to the next (a resolve makes one batch per
  // range of pixels); a second batch alive on the same thread has rows of its own.
  explicit CompositeBatch(glm::vec4 background);
  ~CompositeBatch();
  CompositeBatch(const CompositeBatch&) = delete;
  CompositeBatch& operator=(const CompositeBatch&) = delete;

  // Composites keys[0, n), sorted ascending (front to back), over the background into *out:
  // now or by flush(). The keys are read (decoded) before add() returns.
  void add(const uint64_t* keys, uint32_t n, glm::vec4* out) {
    if (!n) {
      *out = mBackground;
      return;
    }
    if (n > mRowCapacity) {
      addLong(keys, n, out);
      return;
    }
    const int lane = mSize;
    Step* row = mRows.get();
    for (uint32_t s = 0; s < n; ++s, ++row) row->rgba[lane] = uint32_t(keys[n - 1 - s]);
    mCounts[lane] = n;
    mOut[lane] = out;
    if (n > mSteps) mSteps = n;
    if (++mSize == kCapacity) flush();
  }
  void flush();

  // One blend step of the batch: lane j's fragment's colour word (sRGB8_ALPHA8) at rgba[j].
  struct alignas(64) Step {
    uint32_t rgba[kCapacity];
  };

 private:
  // A list longer than the rows hold: more rows, or (past kMaxSteps) blended at once.
  void addLong(const uint64_t* keys, uint32_t n, glm::vec4* out);
  void grow(uint32_t steps);

  glm::vec4 mBackground;
  int mSize = 0;
  uint32_t mSteps = 0;  // the longest list in the batch
  uint32_t mRowCapacity = 0;
  std::unique_ptr<Step[]> mRows;
  bool mThreadRows = false;  // mRows is the thread's, to give back
  uint32_t mCounts[kCapacity];
  glm::vec4* mOut[kCapacity];
};

}  // namespace deepimage::resolve
