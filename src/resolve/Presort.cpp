#include "resolve/Presort.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>

namespace deepimage::resolve {

PresortTemplates::PresortTemplates(const Lfb& lfb, uint32_t maxCount)
    : mWidth(lfb.width()), mTilesX((lfb.width() + kPresortTile - 1) / kPresortTile) {
  const int tilesY = (lfb.height() + kPresortTile - 1) / kPresortTile;
  const size_t tiles = size_t(mTilesX) * size_t(tilesY);
  // The centre of each tile, clamped into the image for partial tiles at the edges.
  auto centre = [&](size_t tile) {
    const int x =
        std::min(int(tile % size_t(mTilesX)) * kPresortTile + kPresortTile / 2, lfb.width() - 1);
    const int y =
        std::min(int(tile / size_t(mTilesX)) * kPresortTile + kPresortTile / 2, lfb.height() - 1);
    return size_t(y) * size_t(lfb.width()) + size_t(x);
  };
  // Templates index with 16 bits; deeper centres simply get no template.
  const uint32_t limit = std::min<uint32_t>(maxCount, 65535);
  std::vector<uint32_t> counts(tiles);
  tbb::parallel_for(size_t(0), tiles, [&](size_t t) {
    const uint32_t n = lfb.count(centre(t));
    counts[t] = n <= limit ? n : 0;
  });
  mOffsets.assign(tiles + 1, 0);
  std::partial_sum(counts.begin(), counts.end(), mOffsets.begin() + 1);
  mPermutations.resize(mOffsets.back());
  tbb::parallel_for(size_t(0), tiles, [&](size_t t) {
    const uint32_t n = counts[t];
    if (n == 0) return;
    std::vector<uint64_t> keys(n);
    lfb.loadKeys(centre(t), keys.data(), n);
    uint16_t* perm = mPermutations.data() + mOffsets[t];
    std::iota(perm, perm + n, uint16_t(0));
    std::stable_sort(perm, perm + n, [&](uint16_t a, uint16_t b) { return keys[a] < keys[b]; });
  });
}

}  // namespace deepimage::resolve
