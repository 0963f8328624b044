#pragma once
// The covered pixel centres of each row of a tile that a triangle can meet (RowSpans.h's
// rowRange), several rows per SIMD vector (Highway, the target chosen at run time). Most
// triangle-tile pairs of the power plant are long thin triangles crossing a tile, whose rows
// hold one or two pixel centres or none. Row by row, each row cost one or two 64-bit divisions
// and a branch on its emptiness that no predictor learns (62% of the rows are empty); here
// each edge's crossing is estimated in double precision, then settled by exact 64-bit tests,
// so the spans are exactly those that testing every pixel centre gives.
#include <cstdint>

namespace deepimage::raster {

// One covered row: (row << 32) | (first << 16) | last, row counted from the first row handed
// in, first and last the columns of its covered pixel centres.
using CoveredRow = uint64_t;

inline int coveredRowIndex(CoveredRow r) {
  return int(r >> 32);
}
inline int coveredRowFirst(CoveredRow r) {
  return int(r >> 16 & 0xffff);
}
inline int coveredRowLast(CoveredRow r) {
  return int(r & 0xffff);
}

// Room coveredRows() may write for `rows` rows: a vector's worth past the last.
inline constexpr int kCoveredRowsSlack = 16;

// The rows among `rows` consecutive ones, the first of which has edge values e at its pixel
// (0, row), that cover a pixel centre of columns [0, columns]: written to out (room for
// rows + kCoveredRowsSlack) in row order; returns their number. stepX and stepY are the edge
// values' steps right and down, bias the top-left rule's (RowSpans.h). Exact for edge values
// below 2^62 with columns below 2^15.
int coveredRows(const int64_t e[3], const int64_t stepX[3], const int64_t stepY[3],
                const uint8_t bias[3], int columns, int rows, CoveredRow* out);

}  // namespace deepimage::raster
