// Compiled once per SIMD target by Highway's foreach_target (see CoveredRows.h).
#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "raster/CoveredRows.cpp"
#include "raster/CoveredRows.h"

#include <hwy/foreach_target.h>  // before highway.h
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace deepimage::raster {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

using DI = hn::ScalableTag<int64_t>;
using DD = hn::Rebind<double, DI>;
using VI = hn::Vec<DI>;
// (Highway has no signed 64-bit <=; a <= b is written !(b < a).)

// For each lane's row, whose edge value at column 0 is v (the bias already subtracted), the
// first column k in [0, columns + 1] with v + k * step >= 0, for step > 0. The estimate
// ceil(-v / step) is within one of the true column: v and step are below 2^62 and the columns
// that matter below 2^15, so the double's relative error of a few 2^-53 moves a quotient of
// that size by far less than one. One exact test each way settles it.
HWY_INLINE VI firstInside(VI v, int64_t step, double invStep, int columns) {
  const DI di;
  const DD dd;
  hn::Vec<DD> t = hn::Ceil(hn::Mul(hn::ConvertTo(dd, hn::Neg(v)), hn::Set(dd, invStep)));
  t = hn::Min(hn::Max(t, hn::Zero(dd)), hn::Set(dd, double(columns + 1)));
  VI k = hn::ConvertTo(di, t);
  const VI s = hn::Set(di, step), one = hn::Set(di, 1);
  VI value = hn::Add(v, hn::Mul(k, s));
  // Outside at k (and k a column): the first inside one is further right.
  const auto right =
      hn::And(hn::Lt(k, hn::Set(di, int64_t(columns) + 1)), hn::Lt(value, hn::Zero(di)));
  k = hn::IfThenElse(right, hn::Add(k, one), k);
  value = hn::IfThenElse(right, hn::Add(value, s), value);
  // Inside at k - 1 (and k - 1 a column): that one is the first.
  const auto left =
      hn::And(hn::Lt(hn::Zero(di), k), hn::Not(hn::Lt(hn::Sub(value, s), hn::Zero(di))));
  return hn::IfThenElse(left, hn::Sub(k, one), k);
}

// The last column k in [-1, columns] with v + k * step >= 0, for step < 0 (invStep = 1 /
// -step): the estimate floor(v / -step), settled the same way.
HWY_INLINE VI lastInside(VI v, int64_t step, double invStep, int columns) {
  const DI di;
  const DD dd;
  hn::Vec<DD> t = hn::Floor(hn::Mul(hn::ConvertTo(dd, v), hn::Set(dd, invStep)));
  t = hn::Min(hn::Max(t, hn::Set(dd, -1.0)), hn::Set(dd, double(columns)));
  VI k = hn::ConvertTo(di, t);
  const VI s = hn::Set(di, step), one = hn::Set(di, 1);
  VI value = hn::Add(v, hn::Mul(k, s));
  // Outside at k (and k a column): the last inside one is further left.
  const auto left = hn::And(hn::Not(hn::Lt(k, hn::Zero(di))), hn::Lt(value, hn::Zero(di)));
  k = hn::IfThenElse(left, hn::Sub(k, one), k);
  value = hn::IfThenElse(left, hn::Sub(value, s), value);
  // Inside at k + 1 (and k + 1 a column): that one is the last.
  const auto right = hn::And(hn::Lt(k, hn::Set(di, int64_t(columns))),
                             hn::Not(hn::Lt(hn::Add(value, s), hn::Zero(di))));
  return hn::IfThenElse(right, hn::Add(k, one), k);
}

// The covered lanes moved to the front, in a register. AVX-512 does it in one instruction,
// which Highway 1.0 does not use for 64-bit lanes (it copies a 2 KiB table to the stack on
// every call); and a compressing store to memory is microcode on AMD's Zen 4, many times
// slower than compressing in a register and storing the whole vector.
template <class M>
HWY_INLINE VI compress(VI v, M mask) {
#if HWY_ARCH_X86 && HWY_TARGET <= HWY_AVX3
  return VI{_mm512_maskz_compress_epi64(mask.raw, v.raw)};
#else
  return hn::Compress(v, mask);
#endif
}

int CoveredRows(const int64_t e[3], const int64_t stepX[3], const int64_t stepY[3],
                const uint8_t bias[3], int columns, int rows, CoveredRow* out) {
  const DI di;
  const int lanes = int(hn::Lanes(di));
  VI v[3], down[3];
  double invStep[3];
  for (int i = 0; i < 3; ++i) {
    v[i] = hn::Add(hn::Set(di, e[i] - bias[i]), hn::Mul(hn::Iota(di, 0), hn::Set(di, stepY[i])));
    down[i] = hn::Set(di, stepY[i] * lanes);
    invStep[i] = stepX[i] ? 1.0 / double(stepX[i] > 0 ? stepX[i] : -stepX[i]) : 0.0;
  }
  const VI zero = hn::Zero(di), lastColumn = hn::Set(di, columns), lane = hn::Iota(di, 0);
  int count = 0;
  for (int row = 0; row < rows; row += lanes) {
    VI first = zero, last = lastColumn;
    for (int i = 0; i < 3; ++i) {
      if (stepX[i] > 0)
        first = hn::Max(first, firstInside(v[i], stepX[i], invStep[i], columns));
      else if (stepX[i] < 0)
        last = hn::Min(last, lastInside(v[i], stepX[i], invStep[i], columns));
      else
        last = hn::IfThenElse(hn::Lt(v[i], zero), hn::Set(di, -1), last);
      v[i] = hn::Add(v[i], down[i]);
    }
    const auto covered = hn::And(hn::Not(hn::Lt(last, first)), hn::FirstN(di, size_t(rows - row)));
    const VI packed = hn::Or(hn::ShiftLeft<32>(hn::Add(lane, hn::Set(di, row))),
                             hn::Or(hn::ShiftLeft<16>(first), last));
    hn::StoreU(compress(packed, covered), di, reinterpret_cast<int64_t*>(out + count));
    count += int(hn::CountTrue(di, covered));
  }
  return count;
}

}  // namespace HWY_NAMESPACE
}  // namespace deepimage::raster
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace deepimage::raster {

HWY_EXPORT(CoveredRows);

int coveredRows(const int64_t e[3], const int64_t stepX[3], const int64_t stepY[3],
                const uint8_t bias[3], int columns, int rows, CoveredRow* out) {
  return HWY_DYNAMIC_DISPATCH(CoveredRows)(e, stepX, stepY, bias, columns, rows, out);
}

}  // namespace deepimage::raster
#endif
