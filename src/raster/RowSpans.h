#pragma once
// A triangle's edge functions in sub-pixel fixed point, and the rows of a screen tile it can
// meet; CoveredRows.h finds each such row's one interval of covered pixel centres. All exact
// integer arithmetic, so the result is the set of pixels that testing each one against GL's
// rules (pixel centres, the top-left rule) gives.
#include <algorithm>
#include <cstdint>

namespace deepimage::raster {

// Edge function of edge (a -> b) at point p, all in sub-pixel fixed point; positive inside.
inline int64_t edgeAt(int32_t ax, int32_t ay, int32_t bx, int32_t by, int64_t px, int64_t py) {
  return int64_t(bx - ax) * (py - ay) - int64_t(by - ay) * (px - ax);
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
