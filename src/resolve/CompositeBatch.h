#pragma once
// `over` compositing of many pixels at once, one pixel per SIMD lane (Highway, the target
// chosen at run time). A pixel's blend is a chain of dependent steps, each waiting for the
// last (a multiply and an add, about 6 cycles), so one pixel at a time leaves most of a core
// idle; sixteen chains side by side fill it. Each lane does overStep's operations in its order
// (no FMA contraction), so every pixel's colour is the bits overStep gives.
//
// add() decodes a list's fragments (unpackSrgb8Alpha8: scalar table loads, cheap) into rows of
// the batch, one row per blend step with each channel's sixteen lanes side by side, so the
// vector blend only loads: no gathers of keys or of the sRGB decode table.
#include <cstdint>
#include <glm/glm.hpp>
#include <memory>

namespace deepimage::resolve {

class CompositeBatch {
 public:
  static constexpr int kCapacity = 16;
  // Longer lists are blended as add() sees them, one fragment after another: the batch's rows
  // (256 bytes a step) stay within the caches.
  static constexpr uint32_t kMaxSteps = 2048;

  explicit CompositeBatch(glm::vec4 background) : mBackground(background) {}
  ~CompositeBatch() { flush(); }
  CompositeBatch(const CompositeBatch&) = delete;
  CompositeBatch& operator=(const CompositeBatch&) = delete;

  // Composites keys[0, n), sorted ascending (front to back), over the background into *out:
  // now or by flush(). The keys are read (decoded) before add() returns.
  void add(const uint64_t* keys, uint32_t n, glm::vec4* out);
  void flush();

  // One blend step of the batch: lane j's fragment (decoded to linear RGB and alpha) for
  // channel c at channel[c][j].
  struct alignas(64) Step {
    float channel[4][kCapacity];
  };

 private:
  void grow(uint32_t steps);

  glm::vec4 mBackground;
  int mSize = 0;
  uint32_t mSteps = 0;  // the longest list in the batch
  uint32_t mRowCapacity = 0;
  std::unique_ptr<Step[]> mRows;
  uint32_t mCounts[kCapacity];
  glm::vec4* mOut[kCapacity];
};

}  // namespace deepimage::resolve
