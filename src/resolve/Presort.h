#pragma once
// Coherent sorting, "presort" (thesis section 6.3): neighbouring pixels of a deep image tend to
// hold their fragments in the same order. The centre pixel of each 16x16 tile is sorted and its
// reordering kept as a template; a pixel with the same count applies the template and checks
// the result, abandoning at the first out-of-order fragment, and only failures are sorted.
#include <cstdint>
#include <vector>

#include "deepimage/Lfb.h"

namespace deepimage::resolve {

inline constexpr int kPresortTile = 16;

class PresortTemplates {
 public:
  // Builds one template per tile from the LFB (in parallel).
  PresortTemplates(const Lfb& lfb, uint32_t maxCount);

  // Writes keys[template[i]] to out in order and returns true when the result is sorted;
  // false (out unspecified) when the pixel's count differs or the order breaks.
  bool apply(size_t pixel, const uint64_t* keys, uint32_t n, uint64_t* out) const {
    const size_t tile = tileOf(pixel);
    const uint32_t begin = mOffsets[tile];
    if (mOffsets[tile + 1] - begin != n || n < 2) return false;
    const uint16_t* perm = mPermutations.data() + begin;
    uint64_t previous = keys[perm[0]];
    out[0] = previous;
    for (uint32_t i = 1; i < n; ++i) {
      const uint64_t k = keys[perm[i]];
      if (k < previous) return false;
      out[i] = previous = k;
    }
    return true;
  }

 private:
  size_t tileOf(size_t pixel) const {
    const size_t x = pixel % size_t(mWidth), y = pixel / size_t(mWidth);
    return (y / kPresortTile) * size_t(mTilesX) + x / kPresortTile;
  }

  int mWidth;
  int mTilesX;
  std::vector<uint32_t> mOffsets;       // per tile, into mPermutations
  std::vector<uint16_t> mPermutations;  // storage index of the i-th nearest fragment
};

}  // namespace deepimage::resolve
