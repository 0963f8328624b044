#pragma once
// Space leaping for deep image raycasting (thesis 7.5): a coarse 3D grid over the capture's
// pixel prisms (cells of cellPixels x cellPixels pixels by a slice of depth), cells that may
// hold geometry marked conservatively, then a chessboard distance transform in three separable
// passes. A cell at distance d has an empty cube of side 2d - 1 cells around it, which a ray may
// cross in one step.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "sampling/PixelTraversal.h"

namespace deepimage::sampling {

// The L-infinity (chessboard) distance in cells from every cell to the nearest occupied one,
// as three 1-D passes (x, then y, then z) like a separable blur. Capped at `cap` (no occupied
// cell at all: every cell is cap).
std::vector<uint16_t> chessboardDistance(const std::vector<uint8_t>& occupied, int nx, int ny,
                                         int nz, uint16_t cap = 0xffff);

class SpaceLeapGrid {
 public:
  SpaceLeapGrid(const CaptureCamera& camera, int cellPixels, float depthMin, float depthMax,
                int depthCells);

  int cellsX() const { return mNx; }
  int cellsY() const { return mNy; }
  int cellsZ() const { return mNz; }

  // Marks every cell the box (image coordinates in pixels, depths) touches.
  void mark(glm::vec2 imageMin, glm::vec2 imageMax, float depthMin, float depthMax);
  // The distance transform; call once after marking, before distance() and leap().
  void finish();

  uint16_t distance(int cx, int cy, int cz) const { return mDistance[index(cx, cy, cz)]; }
  bool marked(int cx, int cy, int cz) const { return distance(cx, cy, cz) == 0; }
  // The cell of an eye-space point, clamped into the grid.
  glm::ivec3 cellOf(glm::vec3 eye) const {
    const glm::vec2 p = mWalls.imagePosition(eye) * mInvCellPixels;
    const float d = (-eye.z - mDepthMin) * mInvDepthStep;
    return {std::clamp(int(std::floor(p.x)), 0, mNx - 1),
            std::clamp(int(std::floor(p.y)), 0, mNy - 1),
            std::clamp(int(std::floor(d)), 0, mNz - 1)};
  }
  // The ray parameter where the ray, at parameter t in cell `cell`, leaves the empty cube the
  // distance transform guarantees around it (t itself when the cell is marked). Never past
  // tMax. The point at t must lie inside the cell (not on its far wall): step past walls.
  float leap(const Ray& ray, float t, glm::ivec3 cell, float tMax) const;
  // Where the ray leaves the cell itself (for walking a marked cell tile by tile).
  float cellExit(const Ray& ray, float t, glm::ivec3 cell, float tMax) const;

  // An orthographic capture's grid is affine in eye space, so a ray is a line in cell units:
  // g(t) = g0 + t gd. The walk then looks cells up and leaves boxes with a multiply per axis
  // (a perspective capture takes the general functions above).
  struct GridRay {
    glm::vec3 g0, gd, inv;  // inv: 1 / gd (inf where the ray is parallel to an axis)
  };
  bool affine() const { return mWalls.orthographic(); }
  GridRay gridRay(const Ray& ray) const;
  glm::ivec3 cellAt(const GridRay& r, float t) const {
    const glm::vec3 g = r.g0 + t * r.gd;
    return {std::clamp(int(std::floor(g.x)), 0, mNx - 1),
            std::clamp(int(std::floor(g.y)), 0, mNy - 1),
            std::clamp(int(std::floor(g.z)), 0, mNz - 1)};
  }
  float leap(const GridRay& r, float t, glm::ivec3 cell, float tMax) const {
    const int d = distance(cell.x, cell.y, cell.z);
    if (d == 0) return t;
    return boxExit(r, t, cell - glm::ivec3(d - 1), cell + glm::ivec3(d - 1), tMax);
  }
  float cellExit(const GridRay& r, float t, glm::ivec3 cell, float tMax) const {
    return boxExit(r, t, cell, cell, tMax);
  }

 private:
  float boxExit(const Ray& ray, float t, glm::ivec3 lo, glm::ivec3 hi, float tMax) const;
  // Cells lo..hi; a side at the grid's edge is open (nothing lies beyond the grid).
  float boxExit(const GridRay& r, float t, glm::ivec3 lo, glm::ivec3 hi, float tMax) const {
    float exit = tMax;
    const glm::ivec3 last(mNx - 1, mNy - 1, mNz - 1);
    for (int a = 0; a < 3; ++a) {
      float c;
      if (r.gd[a] > 0.0f && hi[a] < last[a])
        c = (float(hi[a] + 1) - r.g0[a]) * r.inv[a];
      else if (r.gd[a] < 0.0f && lo[a] > 0)
        c = (float(lo[a]) - r.g0[a]) * r.inv[a];
      else
        continue;
      if (c > t && c < exit) exit = c;
    }
    return exit;
  }
  size_t index(int x, int y, int z) const {
    return (size_t(z) * size_t(mNy) + size_t(y)) * size_t(mNx) + size_t(x);
  }

  PrismWalls mWalls;
  int mCellPixels;
  float mDepthMin, mDepthStep;
  int mNx, mNy, mNz;
  std::vector<uint8_t> mOccupied;
  std::vector<uint16_t> mDistance;
  float mInvCellPixels, mInvDepthStep;  // the lookups multiply
};

}  // namespace deepimage::sampling
