#pragma once
// Which pixels of a screen tile a triangle covers, row by row, from its edge functions in
// sub-pixel fixed point: the rows it can meet, then each row's one interval of covered pixel
// centres. All exact integer arithmetic, so the result is the set of pixels that testing each
// one against GL's rules (pixel centres, the top-left rule) gives.
#include <algorithm>
#include <cstdint>

namespace deepimage::raster {

// Edge function of edge (a -> b) at point p, all in sub-pixel fixed point; positive inside.
inline int64_t edgeAt(int32_t ax, int32_t ay, int32_t bx, int32_t by, int64_t px, int64_t py) {
  return int64_t(bx - ax) * (py - ay) - int64_t(by - ay) * (px - ax);
}

// Bounds narrower than this are scanned; wider ones are solved row by row (see below).
constexpr int kScanWidth = 8;

// Narrows [first, last] to the steps k where value + k * step >= 0: the pixels of a row on the
// inside of one edge (value already has the edge's top-left bias subtracted). Exact integer
// arithmetic, so the span is the same set of pixels that testing each one would give.
// Divides only where the edge crosses [first, last]: where one end decides, it does not
// (most rows of a triangle lie wholly inside at least one of its edges).
inline void narrowSpan(int64_t value, int64_t step, int64_t& first, int64_t& last) {
  if (step > 0) {
    if (value + first * step >= 0) return;  // inside from first on
    if (value + last * step < 0)
      last = -1;  // outside to the end
    else
      first = (-value + step - 1) / step;
  } else if (step < 0) {
    if (value + last * step >= 0) return;  // inside up to last
    if (value + first * step < 0)
      last = -1;
    else
      last = value / -step;
  } else if (value < 0) {
    last = -1;
  }
}

// Pixels whose centres lie inside one row's span of the edges (scanned when narrow, solved
// otherwise) from x0 + first to x0 + last; empty when first > last. A triangle meets a row in
// one interval, so the span is all there is to find.
inline void rowSpan(const int64_t e[3], const int64_t stepX[3], const uint8_t bias[3], int x0,
                    int x1, int64_t& first, int64_t& last) {
  first = 0;
  last = x1 - x0;
  if (x1 - x0 < kScanWidth) {
    int64_t r0 = e[0] - bias[0], r1 = e[1] - bias[1], r2 = e[2] - bias[2];
    int64_t k = 0;
    // Top-left rule: a pixel centre exactly on an edge belongs to the triangle only when the
    // edge is a top or left edge (bias 0); otherwise the edge value must be strictly positive.
    for (; k <= last && (r0 | r1 | r2) < 0; ++k) r0 += stepX[0], r1 += stepX[1], r2 += stepX[2];
    first = k;
    for (; k <= last && (r0 | r1 | r2) >= 0; ++k) r0 += stepX[0], r1 += stepX[1], r2 += stepX[2];
    last = k - 1;
    return;
  }
  for (int i = 0; i < 3 && first <= last; ++i) narrowSpan(e[i] - bias[i], stepX[i], first, last);
}

// Floor and ceiling of a / b for b > 0.
inline int64_t floorDiv(int64_t a, int64_t b) {
  return a >= 0 ? a / b : -((-a + b - 1) / b);
}
inline int64_t ceilDiv(int64_t a, int64_t b) {
  return a >= 0 ? (a + b - 1) / b : -(-a / b);
}

// The rows ky in [0, rows] that can hold a covered pixel of columns kx in [0, columns]: for
// each edge, the rows where its value reaches the bias at one end of the columns or the other
// (the value is linear, so the best end decides). Exact integer bounds, so no covered row is
// skipped; first > last when none can.
inline void rowRange(const int64_t e[3], const int64_t stepX[3], const int64_t stepY[3],
                     const uint8_t bias[3], int columns, int rows, int64_t& first, int64_t& last) {
  first = 0;
  last = rows;
  for (int i = 0; i < 3; ++i) {
    // The edge's best value along a row: at its left end or its right.
    const int64_t best = e[i] + std::max<int64_t>(0, int64_t(columns) * stepX[i]) - bias[i];
    if (stepY[i] > 0)
      first = std::max(first, ceilDiv(-best, stepY[i]));
    else if (stepY[i] < 0)
      last = std::min(last, floorDiv(best, -stepY[i]));
    else if (best < 0)
      last = -1;
  }
}

}  // namespace deepimage::raster
