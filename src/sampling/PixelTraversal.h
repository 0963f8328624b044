#pragma once
// Amanatides and Woo (1987) through the capture's pixel prisms (thesis 7.5, Fig 7.3): a ray in
// the capture's eye space visits, in order, every pixel (or tile between pixel centres) whose
// prism it crosses, with the interval of its parameter inside. Prism walls are planes in eye
// space for both projections (through the eye when perspective), so each step is one
// ray-plane intersection.
#include <algorithm>
#include <cmath>
#include <limits>

#include "sampling/FragmentGeometry.h"
#include "sampling/RayPrimitives.h"

namespace deepimage::sampling {

// A plane n . p = h in eye space.
struct EyePlane {
  glm::vec3 n;
  float h;
  float at(const Ray& r) const {  // the ray's parameter where it meets the plane (inf: never)
    const float den = glm::dot(n, r.direction);
    return den != 0.0f ? (h - glm::dot(n, r.origin)) / den : std::numeric_limits<float>::infinity();
  }
  float side(glm::vec3 p) const { return glm::dot(n, p) - h; }
};

// The prism walls of a capture: image column X (x in pixels, 0 at the left edge), image row Y
// (0 at the top) and depth planes. Image coordinates of an eye point invert eyePosition().
struct PrismWalls {
  CaptureCamera camera;

  // The camera's constants, worked out once: a ray's walk asks for thousands of walls.
  explicit PrismWalls(const CaptureCamera& c);
  EyePlane column(float x) const;
  EyePlane row(float y) const;
  static EyePlane depth(float d) { return {{0.0f, 0.0f, -1.0f}, d}; }  // -z = d
  glm::vec2 imagePosition(glm::vec3 eye) const;                        // in pixels
  bool orthographic() const { return mOrtho; }

 private:
  bool mOrtho;
  float mAspect, mTanHalf, mWidth, mHeight, mInvHalfOrtho, mInvAspect, mInvWidth, mInvHeight;
};

// Orthographic: x_eye = ndc * halfWidth, a plane of constant x. Perspective: x_eye = ndc *
// tan * aspect * (-z), the plane x + s z = 0 through the eye.
inline EyePlane PrismWalls::column(float x) const {
  const float ndc = 2.0f * x * mInvWidth - 1.0f;
  if (mOrtho) return {{1.0f, 0.0f, 0.0f}, ndc * 0.5f * camera.orthoHeight * mAspect};
  return {{1.0f, 0.0f, ndc * mTanHalf * mAspect}, 0.0f};
}

inline EyePlane PrismWalls::row(float y) const {
  const float ndc = 1.0f - 2.0f * y * mInvHeight;
  if (mOrtho) return {{0.0f, 1.0f, 0.0f}, ndc * 0.5f * camera.orthoHeight};
  return {{0.0f, 1.0f, ndc * mTanHalf}, 0.0f};
}

inline glm::vec2 PrismWalls::imagePosition(glm::vec3 eye) const {
  // Orthographic: reciprocals worked out once (the hot path of a ray's walk divides nothing).
  const float inv = mOrtho ? mInvHalfOrtho : 1.0f / (-eye.z * mTanHalf);
  const float ndcX = eye.x * inv * mInvAspect, ndcY = eye.y * inv;
  return {0.5f * (ndcX + 1.0f) * mWidth, 0.5f * (1.0f - ndcY) * mHeight};
}

struct TraversalGrid {
  // Cell i covers image coordinates [offset + i, offset + i + 1): offset 0 visits pixels,
  // 0.5 the tiles between pixel centres (tile i has pixels i and i + 1).
  float offset = 0.0f;
  int first = 0;  // cell indices visited: [first, last] on both axes, clipped per axis below
  int lastX = 0;
  int lastY = 0;
};

// Clips [t0, t1] to the part of the ray inside image columns [x0, x1], rows [y0, y1] (in
// pixels) and depths [depthMin, depthMax]; false when nothing is left.
inline bool clipToPrisms(const PrismWalls& walls, float x0, float x1, float y0, float y1,
                         float depthMin, float depthMax, const Ray& ray, float& t0, float& t1) {
  // Each half-space is side(p) <= 0 with the wall's normal pointing out. Columns grow to the
  // right (+x eye), rows downwards (-y eye).
  const EyePlane cx0 = walls.column(x0), cx1 = walls.column(x1);
  const EyePlane cy0 = walls.row(y0), cy1 = walls.row(y1);
  const EyePlane bounds[6] = {{-cx0.n, -cx0.h},
                              cx1,
                              cy0,
                              {-cy1.n, -cy1.h},
                              {-PrismWalls::depth(depthMin).n, -depthMin},
                              PrismWalls::depth(depthMax)};
  for (const EyePlane& p : bounds) {
    const float den = glm::dot(p.n, ray.direction);
    const float s = p.side(ray.origin);
    if (den == 0.0f) {
      if (s > 0.0f) return false;
      continue;
    }
    const float t = -s / den;
    if (den > 0.0f)
      t1 = std::min(t1, t);
    else
      t0 = std::max(t0, t);
  }
  return t0 < t1;
}

// Calls visit(ix, iy, tEnter, tExit) front to back for each cell the ray crosses within
// [tMin, tMax] and depth [depthMin, depthMax]; visit returns false to stop early.
// The walk of traverseCells over [t0, t1] already clipped to the grid's prisms and depths (a
// caller walking many pieces of one clipped ray clips once).
template <typename Visit>
void traverseClipped(const PrismWalls& walls, const TraversalGrid& grid, const Ray& ray, float t0,
                     float t1, Visit&& visit) {
  if (!(t0 < t1)) return;
  auto pointAt = [&](float t) { return ray.origin + t * ray.direction; };
  const glm::vec2 start = walls.imagePosition(pointAt(t0 + 1e-4f * (t1 - t0))) - grid.offset;
  const glm::vec2 stop = walls.imagePosition(pointAt(t1 - 1e-4f * (t1 - t0))) - grid.offset;
  int ix = std::clamp(int(std::floor(start.x)), grid.first, grid.lastX);
  int iy = std::clamp(int(std::floor(start.y)), grid.first, grid.lastY);
  const int sx = stop.x > start.x ? 1 : (stop.x < start.x ? -1 : 0);
  const int sy = stop.y > start.y ? 1 : (stop.y < start.y ? -1 : 0);
  constexpr float kInf = std::numeric_limits<float>::infinity();
  float t = t0;
  // A wall the segment never reaches may still meet the line (behind the eye): not a step.
  auto ahead = [&](float crossing) { return crossing >= t ? crossing : kInf; };
  // Orthographic walls are planes x = h and y = h: one multiply by the direction's reciprocal.
  const bool ortho = walls.orthographic();
  const float invDx = 1.0f / ray.direction.x, invDy = 1.0f / ray.direction.y;
  auto nextX = [&] {
    if (sx == 0) return kInf;
    const EyePlane w = walls.column(grid.offset + float(ix + (sx > 0 ? 1 : 0)));
    return ahead(ortho ? (w.h - ray.origin.x) * invDx : w.at(ray));
  };
  auto nextY = [&] {
    if (sy == 0) return kInf;
    const EyePlane w = walls.row(grid.offset + float(iy + (sy > 0 ? 1 : 0)));
    return ahead(ortho ? (w.h - ray.origin.y) * invDy : w.at(ray));
  };
  float tx = nextX(), ty = nextY();
  for (;;) {
    const float exit = std::max(t, std::min({tx, ty, t1}));
    if (!visit(ix, iy, t, exit) || exit >= t1) return;
    t = exit;
    if (tx <= ty) {
      ix += sx;
      if (ix < grid.first || ix > grid.lastX) return;
      tx = nextX();
    } else {
      iy += sy;
      if (iy < grid.first || iy > grid.lastY) return;
      ty = nextY();
    }
  }
}

template <typename Visit>
void traverseCells(const PrismWalls& walls, const TraversalGrid& grid, const Ray& ray, float tMin,
                   float tMax, float depthMin, float depthMax, Visit&& visit) {
  float t0 = tMin, t1 = tMax;
  if (!clipToPrisms(walls, grid.offset + float(grid.first), grid.offset + float(grid.lastX + 1),
                    grid.offset + float(grid.first), grid.offset + float(grid.lastY + 1), depthMin,
                    depthMax, ray, t0, t1))
    return;
  traverseClipped(walls, grid, ray, t0, t1, visit);
}

}  // namespace deepimage::sampling
