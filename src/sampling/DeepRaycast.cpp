#include "sampling/DeepRaycast.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <iterator>
#include <limits>
#include <optional>

#include "deepimage/Composite.h"
#include "deepimage/Error.h"
#include "sampling/SpaceLeaping.h"

namespace deepimage::sampling {
namespace {

struct Primitive {
  enum class Kind : uint8_t { Triangle, Patch, Quad };
  Kind kind;
  // Patch corners: p00 (slot 0), p10 (slot 1), p11 (slot 3), p01 (slot 2); triangle and quad
  // corners in group (ring) order.
  glm::vec3 corner[4];
  uint32_t rgba[4];          // straight RGBA8, the fragments' own: unpacked at a hit
  uint32_t fragment[4];      // the corners' fragments: a hit on a corner or edge is theirs
  float depthMin, depthMax;  // over the corners: the primitive lies in their convex hull
};
static_assert(sizeof(Primitive) <= 96);

// What a hit met of the capture's surface: a corner (one fragment), an edge (two) or a
// primitive's inside. Up to four primitives of neighbouring tiles share a fragment and two an
// edge; a ray through a capture pixel centre meets the fragment at a corner of each, and the
// surface point counts once (composite()).
struct SurfacePoint {
  enum class Kind : uint8_t { Corner, Edge, Inside };
  Kind kind;
  uint32_t a, b;  // the fragment(s), a <= b; the primitive's index for Inside
  bool operator==(const SurfacePoint&) const = default;
  bool operator<(const SurfacePoint& o) const {
    return kind != o.kind ? kind < o.kind : (a != o.a ? a < o.a : b < o.b);
  }
};

struct Hit {
  float t;
  glm::vec4 colour;
  SurfacePoint point;
};

// Weights this small are rounding (the edges are closed by 1e-5): the hit is on a corner or an
// edge.
SurfacePoint surfacePoint(const Primitive& p, uint32_t index, const std::array<float, 4>& w,
                          int corners) {
  constexpr float kZero = 2e-4f;
  uint32_t on[4];
  int n = 0;
  for (int i = 0; i < corners; ++i)
    if (std::abs(w[size_t(i)]) > kZero) on[n++] = p.fragment[i];
  if (n == 1) return {SurfacePoint::Kind::Corner, on[0], on[0]};
  if (n == 2) return {SurfacePoint::Kind::Edge, std::min(on[0], on[1]), std::max(on[0], on[1])};
  return {SurfacePoint::Kind::Inside, index, index};
}

// The primitives of every overlapping tile, laid out flat in tile order, with each tile's and
// each primitive's depth bounds apart from the primitives: a ray's step through a tile reads
// 16 bytes for the tile and 8 per primitive to reject what its depths miss, and touches a
// primitive (88 bytes) only to intersect it.
struct TileIndex {
  uint32_t first, last;  // primitives[first .. last]
  glm::vec2 depthRange;  // (min, max) over its primitives
};
struct TilePrimitives {
  std::vector<TileIndex> tiles;
  std::vector<Primitive> primitives;
  std::vector<glm::vec2> depthRange;  // per primitive
  std::vector<uint8_t> lostPixels;    // per capture pixel: 1 where a fragment connects to nothing
};

// One tile's primitives (groups of three or four) appended to `out`; its depth bounds back.
glm::vec2 tilePrimitives(const GeometricDeepImage& deep, const Connectivity& c, size_t t,
                         std::vector<Primitive>& out, std::vector<uint8_t>& connected) {
  const auto& frags = deep.image.fragments();
  const int x0 = c.tileOriginX(int(t % size_t(c.tilesX)));
  const int y0 = c.tileOriginY(int(t / size_t(c.tilesX)));
  glm::vec2 range(std::numeric_limits<float>::max(), -std::numeric_limits<float>::max());
  for (uint64_t g = c.tileOffsets[t]; g < c.tileOffsets[t + 1]; ++g) {
    const FragmentGroup& grp = c.groups[g];
    // Rows run in parallel and neighbouring rows share fragments: every writer stores 1.
    if (grp.size >= 2)
      for (int m = 0; m < grp.size; ++m)
        std::atomic_ref<uint8_t>(connected[grp.fragment[m]]).store(1, std::memory_order_relaxed);
    if (grp.size < 3) continue;
    Primitive p{};
    auto set = [&](int corner, int member) {
      const uint64_t f = grp.fragment[member];
      const int s = grp.slot[member];
      p.corner[corner] = deep.position(f, x0 + kSlotDx[s], y0 + kSlotDy[s]);
      p.rgba[corner] = frags[f].rgba;
      p.fragment[corner] = uint32_t(f);  // the constructor refuses more than 2^32 fragments
    };
    if (grp.kind == FragmentGroup::Kind::Silhouette) {
      p.kind = Primitive::Kind::Quad;
      for (int m = 0; m < 4; ++m) set(m, m);
    } else if (grp.size == 3) {
      p.kind = Primitive::Kind::Triangle;
      for (int m = 0; m < 3; ++m) set(m, m);
    } else {
      p.kind = Primitive::Kind::Patch;
      constexpr int kCornerOfSlot[4] = {0, 1, 3, 2};
      for (int m = 0; m < 4; ++m) set(kCornerOfSlot[grp.slot[m]], m);
    }
    const int n = p.kind == Primitive::Kind::Triangle ? 3 : 4;
    p.depthMin = p.depthMax = -p.corner[0].z;
    for (int i = 1; i < n; ++i) {
      p.depthMin = std::min(p.depthMin, -p.corner[i].z);
      p.depthMax = std::max(p.depthMax, -p.corner[i].z);
    }
    range = {std::min(range.x, p.depthMin), std::max(range.y, p.depthMax)};
    out.push_back(p);
  }
  return range;
}

// Every tile's primitives, rows of tiles in parallel, then laid end to end in tile order.
TilePrimitives buildPrimitives(const GeometricDeepImage& deep, const Connectivity& c,
                               RaycastStats& stats) {
  const DeepImage& image = deep.image;
  std::vector<uint8_t> connected(image.fragments().size(), 0);
  std::vector<std::vector<Primitive>> rows(size_t(c.tilesY));
  std::vector<std::vector<uint32_t>> rowCounts(size_t(c.tilesY));
  TilePrimitives out;
  out.tiles.resize(c.tileCount());
  tbb::parallel_for(0, c.tilesY, [&](int ty) {
    for (int tx = 0; tx < c.tilesX; ++tx) {
      const size_t t = size_t(ty) * size_t(c.tilesX) + size_t(tx), before = rows[size_t(ty)].size();
      out.tiles[t].depthRange = tilePrimitives(deep, c, t, rows[size_t(ty)], connected);
      rowCounts[size_t(ty)].push_back(uint32_t(rows[size_t(ty)].size() - before));
    }
  });
  size_t total = 0;
  for (const auto& row : rows) total += row.size();
  out.primitives.reserve(total);
  out.depthRange.reserve(total);
  size_t t = 0;
  uint32_t next = 0;
  for (int ty = 0; ty < c.tilesY; ++ty) {
    for (uint32_t n : rowCounts[size_t(ty)]) {
      next += n;
      out.tiles[t].first = next - n;
      out.tiles[t].last = next;
      ++t;
    }
    out.primitives.insert(out.primitives.end(), rows[size_t(ty)].begin(), rows[size_t(ty)].end());
  }
  for (const Primitive& p : out.primitives) out.depthRange.push_back({p.depthMin, p.depthMax});
  stats.primitives = out.primitives.size();
  stats.lonelyFragments = uint64_t(std::count(connected.begin(), connected.end(), 0));
  // A covered pixel is lost (in part) when one of its fragments connects to nothing.
  out.lostPixels.assign(image.pixelCount(), 0);
  for (size_t p = 0; p < image.pixelCount(); ++p) {
    const uint64_t first = image.offsets()[p], last = image.offsets()[p + 1];
    if (first == last) continue;
    ++stats.coveredPixels;
    const bool lost =
        std::find(connected.begin() + ptrdiff_t(first), connected.begin() + ptrdiff_t(last), 0) !=
        connected.begin() + ptrdiff_t(last);
    out.lostPixels[p] = lost;
    stats.lostPixels += lost;
  }
  return out;
}

// Straight colour at the hit: the corners' colours by the hit's weights.
void intersect(const Primitive& p, uint32_t index, const Ray& ray, float t0, float t1,
               std::vector<Hit>& hits) {
  switch (p.kind) {
    case Primitive::Kind::Triangle:
    case Primitive::Kind::Quad: {
      auto h = p.kind == Primitive::Kind::Triangle
                   ? intersectTriangle(ray, p.corner[0], p.corner[1], p.corner[2], t0, t1)
                   : intersectQuad(ray, p.corner[0], p.corner[1], p.corner[2], p.corner[3], t0, t1);
      if (!h) return;
      glm::vec4 c(0.0f);
      for (int i = 0; i < 4; ++i) c += h->weights[size_t(i)] * unpackSrgb8Alpha8(p.rgba[i]);
      const int corners = p.kind == Primitive::Kind::Triangle ? 3 : 4;
      hits.push_back({h->t, c, surfacePoint(p, index, h->weights, corners)});
      return;
    }
    case Primitive::Kind::Patch: {
      auto h =
          intersectBilinearPatch(ray, p.corner[0], p.corner[1], p.corner[3], p.corner[2], t0, t1);
      if (!h) return;
      const auto w = bilinearWeights(h->u, h->v);
      glm::vec4 c(0.0f);
      for (int i = 0; i < 4; ++i) c += w[size_t(i)] * unpackSrgb8Alpha8(p.rgba[i]);
      hits.push_back({h->t, c, surfacePoint(p, index, w, 4)});
      return;
    }
  }
}

glm::vec4 composite(std::vector<Hit>& hits, glm::vec4 background) {
  std::sort(hits.begin(), hits.end(), [](const Hit& a, const Hit& b) {
    return a.t < b.t || (a.t == b.t && a.point < b.point);
  });
  // A surface point met twice counts once: a primitive met again where walks overlap by a
  // hair, or a fragment (an edge) met as the corner of several primitives. Their parameters
  // differ by rounding only; another surface met that close keeps its hit.
  size_t kept = 0;
  for (size_t i = 0; i < hits.size(); ++i) {
    const float window = 1e-4f * std::max(1.0f, std::abs(hits[i].t));
    bool seen = false;
    for (size_t j = kept; j-- > 0 && hits[i].t - hits[j].t <= window;)
      if (hits[j].point == hits[i].point) {
        seen = true;
        break;
      }
    if (!seen) hits[kept++] = hits[i];
  }
  hits.resize(kept);
  glm::vec3 colour(0.0f);
  float visibility = 1.0f;
  for (const Hit& h : hits) {
    const glm::vec4 f = glm::clamp(h.colour, 0.0f, 1.0f);
    colour += glm::vec3(f) * (f.a * visibility);
    visibility *= 1.0f - f.a;
  }
  return {colour + glm::vec3(background) * visibility, 1.0f - visibility * (1.0f - background.a)};
}

}  // namespace

ViewRays::ViewRays(const Camera& view, int width, int height, const glm::mat4& worldToCapture)
    : mView(view),
      mWorldToCapture(worldToCapture),
      mEyeToWorld(glm::inverse(view.viewMatrix())),
      mWidth(float(width)),
      mHeight(float(height)),
      mAspect(float(width) / float(height)),
      mTanHalf(std::tan(glm::radians(view.fovYDegrees) * 0.5f)) {}

Ray ViewRays::at(float px, float py) const {
  const float ndcX = 2.0f * px / mWidth - 1.0f, ndcY = 1.0f - 2.0f * py / mHeight;
  glm::vec3 origin, direction;
  if (mView.projection == Projection::Orthographic) {
    const float half = 0.5f * mView.orthoHeight;
    origin = glm::vec3(mEyeToWorld * glm::vec4(ndcX * half * mAspect, ndcY * half, 0.0f, 1.0f));
    direction = glm::vec3(mEyeToWorld * glm::vec4(0.0f, 0.0f, -1.0f, 0.0f));
  } else {
    origin = mView.eye;
    direction =
        glm::vec3(mEyeToWorld * glm::vec4(ndcX * mTanHalf * mAspect, ndcY * mTanHalf, -1.0f, 0.0f));
  }
  return {glm::vec3(mWorldToCapture * glm::vec4(origin, 1.0f)),
          glm::normalize(glm::vec3(mWorldToCapture * glm::vec4(direction, 0.0f)))};
}

Ray viewRay(const Camera& view, int width, int height, float px, float py,
            const glm::mat4& worldToCapture) {
  return ViewRays(view, width, height, worldToCapture).at(px, py);
}

struct DeepRaycaster::Prepared {
  GeometricDeepImage deep;
  RaycastOptions options;
  RaycastStats stats;  // what setup counted
  bool empty = true;
  float dMin = 0.0f, dMax = 0.0f;
  PrismWalls walls;
  TilePrimitives tiles;
  std::optional<SpaceLeapGrid> grid;
  float cellEye = 0.0f;  // a grid cell's width in eye space
};

DeepRaycaster::DeepRaycaster(const GeometricDeepImage& deep, const RaycastOptions& options)
    : m(new Prepared{deep, options, {}, true, 0.0f, 0.0f, PrismWalls{deep.camera}, {}, {}, 0.0f}) {
  RaycastStats& stats = m->stats;
  const DeepImage& image = deep.image;
  const auto& frags = image.fragments();
  float dMin = std::numeric_limits<float>::max(), dMax = 0.0f;
  for (const Fragment& f : frags) {
    dMin = std::min(dMin, f.depth);
    dMax = std::max(dMax, f.depth);
  }
  if (frags.empty() || image.width() < 2 || image.height() < 2) return;
  if (frags.size() > std::numeric_limits<uint32_t>::max())
    throw Error("raycasting a deep image: " + std::to_string(frags.size()) +
                " fragments, more than the 2^32 a primitive's corners can name");
  m->empty = false;
  // A margin so surfaces at the extremes are inside the clipped volume.
  const float margin = 1e-3f * std::max(dMax - dMin, 1.0f);
  dMin = std::max(dMin - margin, 1e-6f);
  dMax += margin;
  m->dMin = dMin;
  m->dMax = dMax;
  const PrismWalls& walls = m->walls;
  TilePrimitives& tiles = m->tiles;
  std::optional<SpaceLeapGrid>& grid = m->grid;
  float& cellEye = m->cellEye;
  if (!options.quadsOnly) {
    const Connectivity c = connectTiles(deep, TileMode::Overlapping, options.connect);
    tiles = buildPrimitives(deep, c, stats);
    if (options.spaceLeaping) {
      const int cellPixels = std::max(options.leapCellPixels, 1);
      cellEye = float(cellPixels) * deep.camera.pixelSize(0.5f * (dMin + dMax));
      int depthCells = options.leapDepthCells;
      float gridMax = dMax;
      if (depthCells <= 0) {
        depthCells = std::clamp(int(std::ceil((dMax - dMin) / cellEye)), 1, 1024);
        gridMax = std::max(dMax, dMin + cellEye * float(depthCells));
      }
      grid.emplace(deep.camera, cellPixels, dMin, gridMax, depthCells);
      for (const Primitive& p : tiles.primitives) {
        glm::vec2 lo(1e30f), hi(-1e30f);
        float d0 = 1e30f, d1 = -1e30f;
        const int n = p.kind == Primitive::Kind::Triangle ? 3 : 4;
        for (int i = 0; i < n; ++i) {
          const glm::vec2 q = walls.imagePosition(p.corner[i]);
          lo = glm::min(lo, q);
          hi = glm::max(hi, q);
          d0 = std::min(d0, -p.corner[i].z);
          d1 = std::max(d1, -p.corner[i].z);
        }
        grid->mark(lo, hi, d0, d1);
      }
      grid->finish();
    }
  }
}

DeepRaycaster::~DeepRaycaster() = default;

const RaycastStats& DeepRaycaster::setupStats() const {
  return m->stats;
}

const std::vector<uint8_t>& DeepRaycaster::lostPixelMask() const {
  return m->tiles.lostPixels;
}

Image DeepRaycaster::render(const glm::mat4& worldToCapture, const Camera& view, int width,
                            int height, RaycastStats* statsOut) const {
  RaycastStats stats = m->stats;
  const RaycastOptions& options = m->options;
  Image out(width, height, options.background);
  if (m->empty) {
    if (statsOut) *statsOut = stats;
    return out;
  }
  const DeepImage& image = m->deep.image;
  const auto& frags = image.fragments();
  const float dMin = m->dMin, dMax = m->dMax, cellEye = m->cellEye;
  const PrismWalls& walls = m->walls;
  const TilePrimitives& tiles = m->tiles;
  const std::optional<SpaceLeapGrid>& grid = m->grid;
  const ViewRays rays(view, width, height, worldToCapture);
  std::atomic<uint64_t> hitCount{0}, tileCount{0}, leapCount{0};
  const int tilesX = std::max(1, image.width() - 1);
  tbb::parallel_for(0, height, [&](int y) {
    std::vector<Hit> hits;
    uint64_t rowHits = 0, rowTiles = 0, rowLeaps = 0;
    for (int x = 0; x < width; ++x) {
      const Ray ray = rays.at(float(x) + 0.5f, float(y) + 0.5f);
      hits.clear();
      if (options.quadsOnly) {
        // Each fragment a quad across its pixel at its depth: the plane -z = depth, inside the
        // pixel's prism.
        const TraversalGrid pixels{0.0f, 0, image.width() - 1, image.height() - 1};
        traverseCells(
            walls, pixels, ray, 0.0f, 1e30f, dMin, dMax, [&](int ix, int iy, float t0, float t1) {
              ++rowTiles;
              const size_t p = size_t(iy) * size_t(image.width()) + size_t(ix);
              for (uint64_t f = image.offsets()[p]; f < image.offsets()[p + 1]; ++f) {
                const float t = PrismWalls::depth(frags[f].depth).at(ray);
                if (t >= t0 && t < t1)
                  hits.push_back({t,
                                  unpackSrgb8Alpha8(frags[f].rgba),
                                  {SurfacePoint::Kind::Corner, uint32_t(f), uint32_t(f)}});
              }
              return true;
            });
      } else {
        const TraversalGrid between{0.5f, 0, image.width() - 2, image.height() - 2};
        // A ray along a wall between tiles (every ray from the capture camera runs along two:
        // through a pixel centre, down the prism's axis) meets the primitives of the tiles on
        // both sides, while the walk visits one: each step then visits both. -1: not along one.
        int wallX = -1, wallY = -1;
        auto visitTile = [&](int ix, int iy, float t0, float t1) {
          ++rowTiles;
          const size_t here = size_t(iy) * size_t(tilesX) + size_t(ix);
          const bool alongWall = wallX >= 0 || wallY >= 0;
          // Most steps meet an empty tile: leave before any arithmetic.
          if (!alongWall && tiles.tiles[here].first == tiles.tiles[here].last) return true;
          const float slack = 1e-5f * std::max(1.0f, t1);
          const float ta = t0 - slack, tb = t1 + slack;
          // The depths the ray spans in this step, widened by far more than any rounding of a
          // hit: a primitive (or tile) wholly outside them cannot be hit here.
          const float da = -(ray.origin.z + ta * ray.direction.z);
          const float db = -(ray.origin.z + tb * ray.direction.z);
          const float pad = 1e-4f * (1.0f + std::max(std::abs(da), std::abs(db)));
          const float lo = std::min(da, db) - pad, hi = std::max(da, db) + pad;
          auto scan = [&](size_t t) {
            const TileIndex& tile = tiles.tiles[t];
            if (tile.first == tile.last || tile.depthRange.y < lo || tile.depthRange.x > hi) return;
            for (uint32_t i = tile.first; i < tile.last; ++i) {
              const glm::vec2 range = tiles.depthRange[i];
              if (range.y < lo || range.x > hi) continue;
              intersect(tiles.primitives[i], i, ray, ta, tb, hits);
            }
          };
          if (!alongWall) {
            scan(here);
            return true;
          }
          const int x0 = wallX < 0 ? ix : std::max(wallX - 1, 0);
          const int x1 = wallX < 0 ? ix : std::min(wallX, tilesX - 1);
          const int y0 = wallY < 0 ? iy : std::max(wallY - 1, 0);
          const int y1 = wallY < 0 ? iy : std::min(wallY, image.height() - 2);
          for (int ty = y0; ty <= y1; ++ty)
            for (int tx = x0; tx <= x1; ++tx) scan(size_t(ty) * size_t(tilesX) + size_t(tx));
          return true;
        };
        // Clipped a hair outside the outer pixel centres, where rays along the image's edge run.
        constexpr float kAlong = 1e-3f;  // in pixels
        float t0 = 0.0f, t1 = 1e30f;
        if (clipToPrisms(walls, 0.5f - kAlong, float(image.width()) - 0.5f + kAlong, 0.5f - kAlong,
                         float(image.height()) - 0.5f + kAlong, dMin, dMax, ray, t0, t1)) {
          const glm::vec2 start = walls.imagePosition(ray.origin + t0 * ray.direction) - 0.5f;
          const glm::vec2 stop = walls.imagePosition(ray.origin + t1 * ray.direction) - 0.5f;
          auto wallAlong = [&](float a, float b) {
            const float w = std::round(a);
            return std::abs(b - a) <= kAlong && std::abs(a - w) <= kAlong ? int(w) : -1;
          };
          wallX = wallAlong(start.x, stop.x);
          wallY = wallAlong(start.y, stop.y);
          if (!grid) {
            traverseClipped(walls, between, ray, t0, t1, visitTile);
          } else {
            // Leap across empty cubes; walk marked cells tile by tile. A cell is looked up a
            // thousandth of a cell past t, so a point on a wall is read as in the cell it
            // enters; walks start at t itself, so nothing just past a wall is skipped.
            // A run of marked cells is walked in one go, as without leaping.
            const float hair = 1e-3f * cellEye;
            auto walk = [&](auto cellAt, auto leap, auto cellExit) {
              float t = t0;
              glm::ivec3 cell = cellAt(t);
              while (t < t1) {
                const float next = leap(t, cell);
                if (next > t) {
                  ++rowLeaps;
                  t = std::max(next, t + hair);  // progress even where a wall is met twice
                  if (t < t1) cell = cellAt(t);
                  continue;
                }
                float end = t;
                do {
                  end = std::max(cellExit(end, cell), end + hair);
                  if (end >= t1) break;
                  cell = cellAt(end);
                } while (grid->marked(cell.x, cell.y, cell.z));
                traverseClipped(walls, between, ray, t, std::min(end, t1), visitTile);
                t = end;
              }
            };
            if (grid->affine()) {
              const SpaceLeapGrid::GridRay g = grid->gridRay(ray);
              walk([&](float at) { return grid->cellAt(g, at + hair); },
                   [&](float at, glm::ivec3 c) { return grid->leap(g, at, c, t1); },
                   [&](float at, glm::ivec3 c) { return grid->cellExit(g, at, c, t1); });
            } else {
              walk([&](float at) { return grid->cellOf(ray.origin + (at + hair) * ray.direction); },
                   [&](float at, glm::ivec3 c) { return grid->leap(ray, at, c, t1); },
                   [&](float at, glm::ivec3 c) { return grid->cellExit(ray, at, c, t1); });
            }
          }
        }
      }
      rowHits += hits.size();
      out.at(x, y) = composite(hits, options.background);
    }
    hitCount += rowHits;
    tileCount += rowTiles;
    leapCount += rowLeaps;
  });
  stats.hits = hitCount;
  stats.tilesVisited = tileCount;
  stats.leaps = leapCount;
  if (statsOut) *statsOut = stats;
  return out;
}

Image raycastDeepImage(const GeometricDeepImage& deep, const glm::mat4& worldToCapture,
                       const Camera& view, int width, int height, const RaycastOptions& options,
                       RaycastStats* stats) {
  return DeepRaycaster(deep, options).render(worldToCapture, view, width, height, stats);
}

}  // namespace deepimage::sampling
