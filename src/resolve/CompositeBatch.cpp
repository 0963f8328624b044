// Compiled once per SIMD target by Highway's foreach_target, and with -ffp-contract=off (see
// CMakeLists.txt): a fused multiply-add would round differently from overStep.
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "resolve/CompositeBatch.cpp"
#include "resolve/CompositeBatch.h"

#include <hwy/foreach_target.h>  // before highway.h
#include <hwy/highway.h>

#include <algorithm>
#include <cstring>

#include "resolve/PixelKernels.h"

HWY_BEFORE_NAMESPACE();
namespace deepimage::resolve {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// At most a batch's lanes (a row's width), whatever the target's vectors hold.
using DF = hn::CappedTag<float, CompositeBatch::kCapacity>;
using DI = hn::RebindToSigned<DF>;

// overStep for lanes [first, first + lanes) of the rows: each step's words decoded to linear
// RGB (kSrgbDecode, gathered) and alpha (float(code) * (1 / 255), as unpackSrgb8Alpha8), then
// rgb * a + c * (1 - a) and a + c.a * (1 - a), from each lane's last fragment (row 0) to its
// first. Lanes past their list's end (count[j] <= s) keep their colour; their words, stale or
// zero, still index the table safely.
void CompositeOver(const CompositeBatch::Step* rows, const int32_t* count, glm::vec4* const* out,
                   int size, const float* background) {
  const DF df;
  const DI di;
  const int lanes = int(hn::Lanes(df));
  const auto one = hn::Set(df, 1.0f);
  const auto byteMask = hn::Set(di, 0xff);
  const auto alphaScale = hn::Set(df, 1.0f / 255.0f);
  for (int first = 0; first < size; first += lanes) {
    const auto n = hn::LoadU(di, count + first);
    const int steps = int(hn::GetLane(hn::MaxOfLanes(di, n)));
    auto c0 = hn::Set(df, background[0]), c1 = hn::Set(df, background[1]);
    auto c2 = hn::Set(df, background[2]), c3 = hn::Set(df, background[3]);
    for (int s = 0; s < steps; ++s) {
      const auto active = hn::RebindMask(df, hn::Lt(hn::Set(di, s), n));
      const auto word = hn::LoadU(di, reinterpret_cast<const int32_t*>(rows[s].rgba) + first);
      const auto r = hn::GatherIndex(df, kSrgbDecode, hn::And(word, byteMask));
      const auto g = hn::GatherIndex(df, kSrgbDecode, hn::And(hn::ShiftRight<8>(word), byteMask));
      const auto b = hn::GatherIndex(df, kSrgbDecode, hn::And(hn::ShiftRight<16>(word), byteMask));
      const auto a =
          hn::Mul(hn::ConvertTo(df, hn::And(hn::ShiftRight<24>(word), byteMask)), alphaScale);
      const auto rest = hn::Sub(one, a);
      c0 = hn::IfThenElse(active, hn::Add(hn::Mul(r, a), hn::Mul(c0, rest)), c0);
      c1 = hn::IfThenElse(active, hn::Add(hn::Mul(g, a), hn::Mul(c1, rest)), c1);
      c2 = hn::IfThenElse(active, hn::Add(hn::Mul(b, a), hn::Mul(c2, rest)), c2);
      c3 = hn::IfThenElse(active, hn::Add(a, hn::Mul(c3, rest)), c3);
    }
    HWY_ALIGN float channel[4][CompositeBatch::kCapacity];
    hn::Store(c0, df, channel[0]);
    hn::Store(c1, df, channel[1]);
    hn::Store(c2, df, channel[2]);
    hn::Store(c3, df, channel[3]);
    for (int j = 0; j < std::min(lanes, size - first); ++j)
      *out[first + j] = glm::vec4(channel[0][j], channel[1][j], channel[2][j], channel[3][j]);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace deepimage::resolve
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace deepimage::resolve {

HWY_EXPORT(CompositeOver);

namespace {
struct ThreadRows {
  std::unique_ptr<CompositeBatch::Step[]> rows;
  uint32_t capacity = 0;
  bool lent = false;
};
thread_local ThreadRows tRows;
}  // namespace

CompositeBatch::CompositeBatch(glm::vec4 background) : mBackground(background) {
  if (tRows.lent) return;
  tRows.lent = true;
  mThreadRows = true;
  mRows = std::move(tRows.rows);
  mRowCapacity = tRows.capacity;
}

CompositeBatch::~CompositeBatch() {
  flush();
  if (!mThreadRows) return;
  tRows.rows = std::move(mRows);
  tRows.capacity = mRowCapacity;
  tRows.lent = false;
}

void CompositeBatch::grow(uint32_t steps) {
  const uint32_t capacity = std::max(steps, std::min(kMaxSteps, std::max(64u, 2 * mRowCapacity)));
  std::unique_ptr<Step[]> rows(new Step[capacity]());  // zeros: every lane reads finite floats
  if (mSteps) std::memcpy(rows.get(), mRows.get(), mSteps * sizeof(Step));
  mRows = std::move(rows);
  mRowCapacity = capacity;
}

void CompositeBatch::addLong(const uint64_t* keys, uint32_t n, glm::vec4* out) {
  if (n > kMaxSteps) {
    *out = compositeSorted(keys, n, {mBackground, CompositeOperator::Over, 0.0f});
    return;
  }
  grow(n);
  add(keys, n, out);
}

void CompositeBatch::flush() {
  if (!mSize) return;
  const float background[4] = {mBackground.r, mBackground.g, mBackground.b, mBackground.a};
  alignas(64) int32_t count[kCapacity] = {};  // lanes past the batch's size blend nothing
  for (int j = 0; j < mSize; ++j) count[j] = int32_t(mCounts[j]);
  HWY_DYNAMIC_DISPATCH(CompositeOver)(mRows.get(), count, mOut, mSize, background);
  mSize = 0;
  mSteps = 0;
}

}  // namespace deepimage::resolve
#endif
