// Compiled once per SIMD target by Highway's foreach_target, and with -ffp-contract=off (see
// CMakeLists.txt): a fused multiply-add would round differently from overStep.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "resolve/CompositeBatch.cpp"
#include "resolve/CompositeBatch.h"

#include <hwy/foreach_target.h>  // before highway.h
#include <hwy/highway.h>

#include <algorithm>
#include <cstddef>
#include <limits>

#include "deepimage/Srgb.h"
#include "resolve/PixelKernels.h"

HWY_BEFORE_NAMESPACE();
namespace deepimage::resolve {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;

// Lanes [first, first + lanes) of the batch, or fewer at its end; false (and nothing written)
// where the lists lie too far apart for 32-bit gather indices, which the caller then blends
// one pixel at a time.
bool compositeLanes(const uint64_t* const* keys, const uint32_t* counts, glm::vec4* const* out,
                    int first, int size, const float* background) {
  const DF df;
  const DI di;
  const int lanes = int(hn::Lanes(df));
  const int used = std::min(lanes, size - first);
  // Each lane's last key (blended first), as an index of 32-bit words from the first lane's
  // keys: the colour is a key's low word.
  HWY_ALIGN int32_t start[HWY_MAX_BYTES / sizeof(int32_t)] = {};
  HWY_ALIGN int32_t count[HWY_MAX_BYTES / sizeof(int32_t)] = {};
  const uint64_t* base = keys[first];
  for (int j = 0; j < used; ++j) {
    const ptrdiff_t words = 2 * ((keys[first + j] - base) + ptrdiff_t(counts[first + j]) - 1);
    if (words < 0 || words > std::numeric_limits<int32_t>::max()) return false;
    start[j] = int32_t(words);
    count[j] = int32_t(counts[first + j]);
  }
  const auto n = hn::Load(di, count);
  const auto last = hn::Load(di, start);
  const int steps = int(hn::GetLane(hn::MaxOfLanes(di, n)));
  const int32_t* words = reinterpret_cast<const int32_t*>(base);
  const auto byte = hn::Set(di, 0xff);
  const auto k = hn::Set(df, 1.0f / 255.0f), one = hn::Set(df, 1.0f);
  auto c0 = hn::Set(df, background[0]), c1 = hn::Set(df, background[1]);
  auto c2 = hn::Set(df, background[2]), c3 = hn::Set(df, background[3]);
  for (int s = 0; s < steps; ++s) {
    const auto active = hn::RebindMask(df, hn::Lt(hn::Set(di, s), n));
    // Inactive lanes read the first lane's first key (lanes hold at least one) and keep
    // their colour.
    const auto index =
        hn::IfThenElseZero(hn::RebindMask(di, active), hn::Sub(last, hn::Set(di, 2 * s)));
    const auto rgba = hn::GatherIndex(di, words, index);
    // unpackSrgb8Alpha8 (the decode table, gathered), then overStep: rgb * a + c * (1 - a),
    // and a + c.a * (1 - a).
    const auto r = hn::GatherIndex(df, kSrgbDecode, hn::And(rgba, byte));
    const auto g = hn::GatherIndex(df, kSrgbDecode, hn::And(hn::ShiftRight<8>(rgba), byte));
    const auto b = hn::GatherIndex(df, kSrgbDecode, hn::And(hn::ShiftRight<16>(rgba), byte));
    const auto a = hn::Mul(hn::ConvertTo(df, hn::And(hn::ShiftRight<24>(rgba), byte)), k);
    const auto rest = hn::Sub(one, a);
    c0 = hn::IfThenElse(active, hn::Add(hn::Mul(r, a), hn::Mul(c0, rest)), c0);
    c1 = hn::IfThenElse(active, hn::Add(hn::Mul(g, a), hn::Mul(c1, rest)), c1);
    c2 = hn::IfThenElse(active, hn::Add(hn::Mul(b, a), hn::Mul(c2, rest)), c2);
    c3 = hn::IfThenElse(active, hn::Add(a, hn::Mul(c3, rest)), c3);
  }
  HWY_ALIGN float channel[4][HWY_MAX_BYTES / sizeof(float)];
  hn::Store(c0, df, channel[0]);
  hn::Store(c1, df, channel[1]);
  hn::Store(c2, df, channel[2]);
  hn::Store(c3, df, channel[3]);
  for (int j = 0; j < used; ++j)
    *out[first + j] = glm::vec4(channel[0][j], channel[1][j], channel[2][j], channel[3][j]);
  return true;
}

void CompositeOver(const uint64_t* const* keys, const uint32_t* counts, glm::vec4* const* out,
                   int size, const float* background) {
  const int lanes = int(hn::Lanes(DF()));
  for (int first = 0; first < size; first += lanes) {
    if (compositeLanes(keys, counts, out, first, size, background)) continue;
    const CompositeSpec over{glm::vec4(background[0], background[1], background[2], background[3]),
                             CompositeOperator::Over, 0.0f};
    for (int j = first; j < std::min(size, first + lanes); ++j)
      *out[j] = compositeSorted(keys[j], counts[j], over);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace deepimage::resolve
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace deepimage::resolve {

HWY_EXPORT(CompositeOver);

void CompositeBatch::flush() {
  if (!mSize) return;
  const float background[4] = {mBackground.r, mBackground.g, mBackground.b, mBackground.a};
  HWY_DYNAMIC_DISPATCH(CompositeOver)(mKeys, mCounts, mOut, mSize, background);
  mSize = 0;
}

}  // namespace deepimage::resolve
#endif
