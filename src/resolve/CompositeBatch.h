#pragma once
// `over` compositing of many pixels at once, one pixel per SIMD lane (Highway, the target
// chosen at run time). A pixel's blend is a chain of dependent steps, each waiting for the
// last (a multiply and an add, about 6 cycles), so one pixel at a time leaves most of a core
// idle; sixteen chains side by side fill it. Each lane does overStep's operations in its order
// (no FMA contraction), so every pixel's colour is the bits overStep gives.
#include <cstdint>
#include <glm/glm.hpp>

namespace deepimage::resolve {

class CompositeBatch {
 public:
  static constexpr int kCapacity = 16;

  explicit CompositeBatch(glm::vec4 background) : mBackground(background) {}
  ~CompositeBatch() { flush(); }
  CompositeBatch(const CompositeBatch&) = delete;
  CompositeBatch& operator=(const CompositeBatch&) = delete;

  // Composites keys[0, n), sorted ascending (front to back), over the background into *out:
  // now or by flush(). The keys must stay where they are until then.
  void add(const uint64_t* keys, uint32_t n, glm::vec4* out) {
    if (!n) {
      *out = mBackground;
      return;
    }
    mKeys[mSize] = keys;
    mCounts[mSize] = n;
    mOut[mSize] = out;
    if (++mSize == kCapacity) flush();
  }
  void flush();

 private:
  glm::vec4 mBackground;
  int mSize = 0;
  const uint64_t* mKeys[kCapacity];
  uint32_t mCounts[kCapacity];
  glm::vec4* mOut[kCapacity];
};

}  // namespace deepimage::resolve
