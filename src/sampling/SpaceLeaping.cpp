#include "sampling/SpaceLeaping.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace deepimage::sampling {
namespace {

// One line of a pass: out[i] = min over j of max(|i - j|, in[j]) (in[j] = 0 where occupied,
// cap where not yet reached). The search widens from i and stops once the radius alone is no
// better than what was found, so it costs about the distance, not the line's length.
void passLine(const uint16_t* in, uint16_t* out, int n, size_t stride, uint16_t cap) {
  bool any = false;  // a line with nothing in reach stays at cap: no search at all
  for (int i = 0; i < n && !any; ++i) any = in[size_t(i) * stride] < cap;
  if (!any) {
    for (int i = 0; i < n; ++i) out[size_t(i) * stride] = cap;
    return;
  }
  for (int i = 0; i < n; ++i) {
    int best = in[size_t(i) * stride];
    for (int r = 1; r < best; ++r) {
      const int lo = i - r, hi = i + r;
      if (lo < 0 && hi >= n) break;
      if (lo >= 0) best = std::min(best, std::max(r, int(in[size_t(lo) * stride])));
      if (hi < n) best = std::min(best, std::max(r, int(in[size_t(hi) * stride])));
    }
    out[size_t(i) * stride] = uint16_t(std::min(best, int(cap)));
  }
}

}  // namespace

std::vector<uint16_t> chessboardDistance(const std::vector<uint8_t>& occupied, int nx, int ny,
                                         int nz, uint16_t cap) {
  std::vector<uint16_t> a(occupied.size()), b(occupied.size());
  for (size_t i = 0; i < occupied.size(); ++i) a[i] = occupied[i] ? 0 : cap;
  const size_t sx = 1, sy = size_t(nx), sz = size_t(nx) * size_t(ny);
  // Lines of a pass are independent: slices in parallel.
  tbb::parallel_for(0, nz, [&](int z) {  // along x
    for (int y = 0; y < ny; ++y) passLine(&a[z * sz + y * sy], &b[z * sz + y * sy], nx, sx, cap);
  });
  tbb::parallel_for(0, nz, [&](int z) {  // along y
    for (int x = 0; x < nx; ++x) passLine(&b[z * sz + x], &a[z * sz + x], ny, sy, cap);
  });
  tbb::parallel_for(0, ny, [&](int y) {  // along z
    for (int x = 0; x < nx; ++x) passLine(&a[y * sy + x], &b[y * sy + x], nz, sz, cap);
  });
  return b;
}

SpaceLeapGrid::SpaceLeapGrid(const CaptureCamera& camera, int cellPixels, float depthMin,
                             float depthMax, int depthCells)
    : mWalls{camera},
      mCellPixels(std::max(cellPixels, 1)),
      mDepthMin(depthMin),
      mDepthStep(std::max(depthMax - depthMin, 1e-6f) / float(std::max(depthCells, 1))),
      mNx((camera.width + mCellPixels - 1) / mCellPixels),
      mNy((camera.height + mCellPixels - 1) / mCellPixels),
      mNz(std::max(depthCells, 1)),
      mOccupied(size_t(mNx) * size_t(mNy) * size_t(mNz), 0),
      mInvCellPixels(1.0f / float(mCellPixels)),
      mInvDepthStep(1.0f / mDepthStep) {}

void SpaceLeapGrid::mark(glm::vec2 imageMin, glm::vec2 imageMax, float depthMin, float depthMax) {
  auto cellX = [&](float x) {
    return std::clamp(int(std::floor(x / float(mCellPixels))), 0, mNx - 1);
  };
  auto cellY = [&](float y) {
    return std::clamp(int(std::floor(y / float(mCellPixels))), 0, mNy - 1);
  };
  auto cellZ = [&](float d) {
    return std::clamp(int(std::floor((d - mDepthMin) / mDepthStep)), 0, mNz - 1);
  };
  for (int z = cellZ(depthMin); z <= cellZ(depthMax); ++z)
    for (int y = cellY(imageMin.y); y <= cellY(imageMax.y); ++y)
      for (int x = cellX(imageMin.x); x <= cellX(imageMax.x); ++x) mOccupied[index(x, y, z)] = 1;
}

void SpaceLeapGrid::finish() {
  mDistance = chessboardDistance(mOccupied, mNx, mNy, mNz);
}

// The first of the box's walls the ray meets after t. Only walls it moves out through count
// (from inside, a wall it moves into lies behind it), so an ortho box costs three divisions. A
// wall through the eye can also meet the line behind it; such a crossing only shortens the
// step, so the leap stays safe.
float SpaceLeapGrid::boxExit(const Ray& ray, float t, glm::ivec3 lo, glm::ivec3 hi,
                             float tMax) const {
  const float cp = float(mCellPixels);
  float exit = tMax;
  // Inside is side > 0 of the low column and depth walls and of the high row wall (rows grow
  // downwards), side < 0 of the others: out through a wall is dot(n, d) against that side.
  auto consider = [&](const EyePlane& w, bool insidePositive) {
    const float den = glm::dot(w.n, ray.direction);
    if (insidePositive ? !(den < 0.0f) : !(den > 0.0f)) return;
    const float c = (w.h - glm::dot(w.n, ray.origin)) / den;
    if (c > t && c < exit) exit = c;
  };
  consider(mWalls.column(float(lo.x) * cp), true);
  consider(mWalls.column(float(hi.x + 1) * cp), false);
  consider(mWalls.row(float(lo.y) * cp), false);
  consider(mWalls.row(float(hi.y + 1) * cp), true);
  consider(PrismWalls::depth(mDepthMin + float(lo.z) * mDepthStep), true);
  consider(PrismWalls::depth(mDepthMin + float(hi.z + 1) * mDepthStep), false);
  return exit;
}

float SpaceLeapGrid::leap(const Ray& ray, float t, glm::ivec3 cell, float tMax) const {
  const int d = distance(cell.x, cell.y, cell.z);
  if (d == 0) return t;
  // Cells within d - 1 are empty; outside the grid there is nothing at all.
  glm::ivec3 lo = cell - glm::ivec3(d - 1), hi = cell + glm::ivec3(d - 1);
  const glm::ivec3 last(mNx - 1, mNy - 1, mNz - 1);
  for (int a = 0; a < 3; ++a) {
    if (lo[a] <= 0) lo[a] = -1000000;
    if (hi[a] >= last[a]) hi[a] = 1000000;
  }
  return boxExit(ray, t, lo, hi, tMax);
}

// Image position is affine in eye x and y when orthographic, depth is -z: cell units follow.
SpaceLeapGrid::GridRay SpaceLeapGrid::gridRay(const Ray& ray) const {
  const glm::vec3 o = ray.origin, d = ray.direction;
  const glm::vec2 p0 = mWalls.imagePosition(o), p1 = mWalls.imagePosition(o + d);
  GridRay r;
  r.g0 = {p0 * mInvCellPixels, (-o.z - mDepthMin) * mInvDepthStep};
  r.gd = {(p1 - p0) * mInvCellPixels, -d.z * mInvDepthStep};
  r.inv = 1.0f / r.gd;
  return r;
}

float SpaceLeapGrid::cellExit(const Ray& ray, float t, glm::ivec3 cell, float tMax) const {
  return boxExit(ray, t, cell, cell, tMax);
}

}  // namespace deepimage::sampling
