// The Embree peer: every hit along one primary ray per pixel centre, collected by a context
// filter that records the hit and rejects it so traversal goes on to the next one. Hits are
// stored compactly while tracing and shaded afterwards (shading inside the callback would run
// with Embree's traversal state live and keep the inner loop large); each 16x16 tile is traced
// (rtcIntersect16 packets of 4x4 pixels by default, about twice as fast as rtcIntersect1 here),
// shaded, sorted and composited by one worker with buffers it reuses for every tile.
//
// What makes the image comparable with the rasterizer's, pixel for pixel:
// - rays through (x + 0.5, y + 0.5) of the same view and projection matrices, row 0 at the top;
// - the ray spans eye depth [near, far] and its parameter t is the eye depth, which is what the
//   rasterizer interpolates into Fragment::depth, and what its near/far clipping bounds;
// - Embree's barycentrics (u, v) on the world-space triangle are the perspective-correct ones,
//   so uv and normals interpolate as in the rasterizer; the uv derivatives for the texture LOD
//   are the same finite differences, the triangle's plane hit by the rays one pixel right and
//   one pixel down;
// - a ray through an edge shared by two triangles hits both in a watertight test; GL's top-left
//   rule, evaluated like the rasterizer's, keeps one (resolveSharedEdges);
// - the same FragmentShader, Fragment::key order and overStep / UnderAccumulator.
// What is left is the rasterizer's own quantization: it snaps vertices to 1/16384 pixel, which
// decides the coverage of pixel centres that close to an edge (see tests/EmbreeTest.cpp).
#include "deepimage/EmbreeRenderer.h"

#include <embree3/rtcore.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>

#include "deepimage/Composite.h"
#include "deepimage/Error.h"
#include "embree/HitAttributes.h"
#include "raster/FragmentShader.h"
#include "raster/SpanShader.h"
#include "raster/TriangleSetup.h"
#include "resolve/CompositeBatch.h"

namespace deepimage {
namespace {

using Clock = std::chrono::steady_clock;

constexpr int kTile = 16;

double msSince(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// This thread's CPU time in ms.
double threadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

// A hit as the filter records it, with the tile-local pixel of its ray (the ray's id); the
// shading pass fills in its fragment's key. 32 bytes: everything else is derived when shading.
struct HitRecord {
  float t;
  float u, v;
  uint32_t geomID;
  uint32_t primID;
  uint32_t pixel;
  uint64_t key;
};
static_assert(sizeof(HitRecord) == 32);

// What shading needs of an instance; its geometry ID in Embree is its index here.
struct InstanceData {
  const glm::vec3* world = nullptr;  // world-space positions, in Embree's vertex buffer
  const uint32_t* indices = nullptr;
  const glm::vec3* normals = nullptr;  // object space, or null: flat normals
  const glm::vec2* uvs = nullptr;      // or null: (0, 0)
  glm::mat3 normalMatrix{1.0f};
  uint32_t material = 0;
};

// GL's coverage rule for a pixel centre on a triangle's edge, evaluated the way the rasterizer
// does (its fixed point, top-left rule): of two triangles sharing an edge through the centre,
// exactly one covers it.
class EdgeRule {
 public:
  EdgeRule(const glm::mat4& viewProj, int width, int height)
      : mViewProj(viewProj), mWidth(float(width)), mHeight(float(height)) {}

  // Whether the triangle covers window point (px, py) (a pixel centre) by GL's rule; true
  // (undecided) where the rasterizer would clip the triangle first, which moves its edges.
  bool covers(const glm::vec3 p[3], double px, double py) const {
    int64_t x[3], y[3];
    for (int i = 0; i < 3; ++i) {
      const glm::vec4 c = mViewProj * glm::vec4(p[i], 1.0f);
      if (!(c.w > 0.0f) || c.z < -c.w || c.z > c.w) return true;
      const float wx = (c.x / c.w * 0.5f + 0.5f) * mWidth;
      const float wy = (0.5f - c.y / c.w * 0.5f) * mHeight;
      if (std::abs(wx) > kGuard || std::abs(wy) > kGuard) return true;
      x[i] = std::lround(wx * float(raster::kSubPixel));
      y[i] = std::lround(wy * float(raster::kSubPixel));
    }
    const int64_t area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
    if (area == 0) return false;  // the rasterizer drops it
    if (area < 0) std::swap(x[1], x[2]), std::swap(y[1], y[2]);
    const int64_t cx = std::llround(px * raster::kSubPixel);
    const int64_t cy = std::llround(py * raster::kSubPixel);
    for (int i = 0; i < 3; ++i) {
      const int a = (i + 1) % 3, b = (i + 2) % 3;
      const int64_t dx = x[b] - x[a], dy = y[b] - y[a];
      const int64_t bias = ((dy == 0 && dx > 0) || dy < 0) ? 0 : 1;  // top or left edge: 0
      if (dx * (cy - y[a]) - dy * (cx - x[a]) - bias < 0) return false;
    }
    return true;
  }

 private:
  static constexpr float kGuard = raster::kGuardBandPixels;
  glm::mat4 mViewProj;
  float mWidth, mHeight;
};

// A hit this close to an edge, in barycentric terms, may be the same surface point reported
// for a neighbouring triangle too: far wider than the float error of a ray through an edge.
constexpr float kEdgeBand = 1e-4f;

// A tile's hits as the filter records them, already grouped by material for the shading: one
// list a material, each in the order Embree reported its hits, and the materials that have
// hits in first-seen order. (Grouping here saves the shading two passes over every hit.)
struct StagedHits {
  std::vector<std::vector<HitRecord>> lists;  // per material slot
  std::vector<uint32_t> materials;
  const uint32_t* slot = nullptr;  // per instance (geometry ID): its material slot

  void add(const HitRecord& h) {
    const uint32_t m = slot[h.geomID];
    std::vector<HitRecord>& list = lists[m];
    if (list.empty()) materials.push_back(m);
    list.push_back(h);
  }
  void clear() {
    for (uint32_t m : materials) lists[m].clear();
    materials.clear();
  }
  size_t size() const {
    size_t n = 0;
    for (uint32_t m : materials) n += lists[m].size();
    return n;
  }
  template <class F>
  void forEach(F&& f) {
    for (uint32_t m : materials)
      for (HitRecord& h : lists[m]) f(h);
  }
};

// The intersect context the filter receives: Embree's own first, then where hits go.
struct CollectContext {
  RTCIntersectContext base;
  StagedHits* hits;
  const InstanceData* instances;
  CullMode cull;
};
static_assert(offsetof(CollectContext, base) == 0);

// Culls like the rasterizer: a counter-clockwise triangle seen from the camera is front facing,
// i.e. its right-handed normal points against the ray.
bool culled(const CollectContext& ctx, const HitRecord& h, glm::vec3 dir) {
  const InstanceData& in = ctx.instances[h.geomID];
  const uint32_t* idx = in.indices + 3 * size_t(h.primID);
  const glm::vec3 p0 = in.world[idx[0]], p1 = in.world[idx[1]], p2 = in.world[idx[2]];
  const float facing = glm::dot(glm::cross(p1 - p0, p2 - p0), dir);
  const bool front = facing < 0.0f;
  return ctx.cull == CullMode::Back ? !front : front;
}

// The id of a packet's lane past the tile's edge. Embree was seen to report hits for such lanes
// despite their valid mask of 0 (a hit for pixel row 10 of a 10-row tile), which wrote past the
// tile's per-pixel tables: the filter drops them.
constexpr uint32_t kNoPixel = ~0u;

void collectHit(const RTCFilterFunctionNArguments* args) {
  const auto& ctx = *reinterpret_cast<const CollectContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] == 0) continue;
    // Rejecting keeps the ray's tfar, so traversal goes on and reports every hit.
    args->valid[i] = 0;
    if (RTCRayN_id(args->ray, args->N, i) == kNoPixel) continue;
    const HitRecord h{RTCRayN_tfar(args->ray, args->N, i),
                      RTCHitN_u(args->hit, args->N, i),
                      RTCHitN_v(args->hit, args->N, i),
                      RTCHitN_geomID(args->hit, args->N, i),
                      RTCHitN_primID(args->hit, args->N, i),
                      RTCRayN_id(args->ray, args->N, i),
                      0};
    if (ctx.cull != CullMode::None) {
      const glm::vec3 dir(RTCRayN_dir_x(args->ray, args->N, i),
                          RTCRayN_dir_y(args->ray, args->N, i),
                          RTCRayN_dir_z(args->ray, args->N, i));
      if (culled(ctx, h, dir)) continue;
    }
    ctx.hits->add(h);
  }
}

// Primary rays of a view: one per pixel centre, with t equal to the eye depth.
class RayGenerator {
 public:
  // viewMatrix, projection: the camera's, or a lens sample's (lensCamera below).
  RayGenerator(const Camera& camera, const glm::mat4& viewMatrix, const glm::mat4& projection,
               int width, int height)
      : mWidth(width), mHeight(height), mNear(camera.nearPlane), mFar(camera.farPlane) {
    const glm::dmat4 toWorld = glm::inverse(glm::dmat4(viewMatrix));
    mRight = glm::dvec3(toWorld[0]);
    mUp = glm::dvec3(toWorld[1]);
    mForward = -glm::dvec3(toWorld[2]);
    mEye = glm::dvec3(toWorld[3]);
    const glm::dmat4 p = glm::dmat4(projection);
    mOrtho = camera.projection == Projection::Orthographic;
    // Eye-space x, y from NDC: on the plane z = -1 (perspective) or anywhere (orthographic).
    mScale = glm::dvec2(1.0 / p[0][0], 1.0 / p[1][1]);
    mOffset = mOrtho ? glm::dvec2(-p[3][0], -p[3][1]) : glm::dvec2(p[2][0], p[2][1]);
  }

  // Through window point (px, py), y down, in pixels.
  void ray(double px, double py, glm::vec3& origin, glm::vec3& dir) const {
    const double ndcX = 2.0 * px / mWidth - 1.0;
    const double ndcY = 1.0 - 2.0 * py / mHeight;
    const double ex = (ndcX + mOffset.x) * mScale.x;
    const double ey = (ndcY + mOffset.y) * mScale.y;
    if (mOrtho) {
      origin = glm::vec3(mEye + mRight * ex + mUp * ey);
      dir = glm::vec3(mForward);
    } else {
      origin = glm::vec3(mEye);
      dir = glm::vec3(mRight * ex + mUp * ey + mForward);  // eye-space z = -1: t is depth
    }
  }
  float nearPlane() const { return mNear; }
  float farPlane() const { return mFar; }

 private:
  int mWidth, mHeight;
  float mNear, mFar;
  bool mOrtho = false;
  glm::dvec3 mEye, mRight, mUp, mForward;
  glm::dvec2 mScale, mOffset;
};

// A thin-lens sample as a camera of its own: the eye moved to the lens point (lx, ly) in eye
// space, the frustum sheared so that the plane at eye depth F projects as before (x/z offset by
// -lx/F). Its rays are the lens's rays, with t still the eye depth.
void lensCamera(glm::vec2 lens, float focus, glm::mat4& viewMatrix, glm::mat4& projection) {
  if (lens == glm::vec2(0.0f)) return;
  viewMatrix = glm::mat4(1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f,
                         -lens.x, -lens.y, 0.0f, 1.0f) *
               viewMatrix;
  projection[2][0] -= projection[0][0] * lens.x / focus;
  projection[2][1] -= projection[1][1] * lens.y / focus;
}

// Where a ray meets the plane of (p0, p1, p2), as barycentrics (u, v) of p1 and p2; false when
// the ray runs along the plane.
bool planeBarycentrics(glm::vec3 o, glm::vec3 d, glm::vec3 p0, glm::vec3 p1, glm::vec3 p2,
                       glm::vec2& uv) {
  const glm::vec3 e1 = p1 - p0, e2 = p2 - p0;
  const glm::vec3 pv = glm::cross(d, e2);
  const float det = glm::dot(e1, pv);
  if (det == 0.0f) return false;
  const float inv = 1.0f / det;
  const glm::vec3 tv = o - p0;
  const glm::vec3 qv = glm::cross(tv, e1);
  uv = glm::vec2(glm::dot(tv, pv), glm::dot(d, qv)) * inv;
  return true;
}

bool nearEdge(const HitRecord& h) {
  return std::min({h.u, h.v, 1.0f - h.u - h.v}) < kEdgeBand;
}

// A watertight ray test reports a ray through an edge or vertex shared by triangles of one
// mesh on several of them, where GL's rule gives the pixel to exactly one. Such a group (hits
// near an edge, one geometry, the same depth, a vertex in common) keeps the hits GL's rule
// covers, or its first hit when the rule covers none of the ones Embree reported: a lone hit
// is never dropped, since its neighbour may have been the one Embree left out.
// Returns the new hit count of the pixel's n hits, compacted in place.
size_t resolveSharedEdges(HitRecord* hits, size_t n, const InstanceData* instances,
                          const EdgeRule& rule, double px, double py,
                          std::vector<uint32_t>& scratch) {
  scratch.clear();
  for (size_t i = 0; i < n; ++i)
    if (nearEdge(hits[i])) scratch.push_back(uint32_t(i));
  if (scratch.size() < 2) return n;
  auto corners = [&](const HitRecord& h, glm::vec3 p[3]) {
    const InstanceData& in = instances[h.geomID];
    const uint32_t* idx = in.indices + 3 * size_t(h.primID);
    for (int k = 0; k < 3; ++k) p[k] = in.world[idx[k]];
  };
  auto touching = [&](const HitRecord& a, const HitRecord& b) {
    if (a.geomID != b.geomID || std::abs(a.t - b.t) > 1e-5f * std::max(a.t, b.t)) return false;
    glm::vec3 pa[3], pb[3];
    corners(a, pa);
    corners(b, pb);
    for (const glm::vec3& p : pa)
      for (const glm::vec3& q : pb)
        if (p == q) return true;
    return false;
  };
  std::vector<bool> drop(scratch.size(), false);
  std::vector<bool> grouped(scratch.size(), false);
  for (size_t i = 0; i < scratch.size(); ++i) {
    if (grouped[i]) continue;
    // The group of hit i: everything touching a member, found by growing the group.
    std::vector<size_t> group{i};
    grouped[i] = true;
    for (size_t g = 0; g < group.size(); ++g)
      for (size_t j = i + 1; j < scratch.size(); ++j)
        if (!grouped[j] && touching(hits[scratch[group[g]]], hits[scratch[j]])) {
          grouped[j] = true;
          group.push_back(j);
        }
    if (group.size() < 2) continue;
    size_t covered = 0;
    for (size_t m : group) {
      glm::vec3 p[3];
      corners(hits[scratch[m]], p);
      drop[m] = !rule.covers(p, px, py);
      covered += !drop[m];
    }
    if (covered == 0) drop[group[0]] = false;
  }
  size_t out = 0, k = 0;
  for (size_t i = 0; i < n; ++i) {
    if (k < scratch.size() && scratch[k] == i) {
      if (drop[k++]) continue;
    }
    hits[out++] = hits[i];
  }
  return out;
}

// Spatial splits (build quality HIGH) reference a triangle from several leaves, and the filter
// sees it once per leaf: keep one hit per triangle. Returns the new count.
size_t removeDuplicateHits(HitRecord* hits, size_t n) {
  auto byPrim = [](const HitRecord& a, const HitRecord& c) {
    return a.geomID != c.geomID ? a.geomID < c.geomID : a.primID < c.primID;
  };
  std::sort(hits, hits + n, byPrim);
  auto same = [](const HitRecord& a, const HitRecord& c) {
    return a.geomID == c.geomID && a.primID == c.primID;
  };
  return size_t(std::unique(hits, hits + n, same) - hits);
}

// A batch of one material's hits on their way through the SIMD shading.
struct HitBatch {
  embree::HitLanes lanes;
  raster::HitShadeInput attributes;
  alignas(64) uint32_t rgba[raster::HitShadeInput::kCapacity];
};

struct Worker {
  std::vector<uint32_t> edgeScratch;
  std::vector<float> rayGrid;  // the tile's rays, for the texture LOD (TileRays)
  std::unique_ptr<HitBatch> batch = std::make_unique<HitBatch>();
  uint64_t shadedHits = 0;
  StagedHits staged;
  std::vector<HitRecord> hits;  // grouped by pixel
  std::vector<uint32_t> ends;   // per pixel of the tile: one past its last hit
  std::vector<uint64_t> keys;
  double traceMs = 0.0, shadeMs = 0.0, sortMs = 0.0, compositeMs = 0.0, shadeCpuMs = 0.0;
  uint64_t totalHits = 0;
  uint32_t maxHits = 0;
};

// What shading a tile's hits needs of the render.
struct TileShading {
  const raster::FragmentShader& shader;
  const InstanceData* instances;
  const RayGenerator& rays;
  double offX, offY;
  bool simd;
  bool constant;  // Shading::Constant
};

// One hit shaded alone with FragmentShader: the reference the SIMD path matches bit for bit.
// The LOD is the rasterizer's: uv one pixel right and one down, on the triangle's plane.
void shadeHitScalar(const TileShading& c, HitRecord& hit, int x0, int y0, int tw) {
  const int x = x0 + int(hit.pixel % uint32_t(tw));
  const int y = y0 + int(hit.pixel / uint32_t(tw));
  const InstanceData& in = c.instances[hit.geomID];
  const uint32_t* idx = in.indices + 3 * size_t(hit.primID);
  const glm::vec3 l(1.0f - hit.u - hit.v, hit.u, hit.v);
  const raster::ShadeMaterial& m = c.shader.material(in.material);
  glm::vec2 uv(0.0f), dx(0.0f), dy(0.0f);
  if (in.uvs) {
    const glm::vec2 a = in.uvs[idx[0]], b = in.uvs[idx[1]], cc = in.uvs[idx[2]];
    uv = l.x * a + l.y * b + l.z * cc;
    if (m.texture) {
      const glm::vec3 p0 = in.world[idx[0]], p1 = in.world[idx[1]], p2 = in.world[idx[2]];
      glm::vec3 o, d;
      glm::vec2 bc;
      c.rays.ray(x + 1.0 + c.offX, y + c.offY, o, d);
      if (planeBarycentrics(o, d, p0, p1, p2, bc))
        dx = (1.0f - bc.x - bc.y) * a + bc.x * b + bc.y * cc - uv;
      c.rays.ray(x + c.offX, y + 1.0 + c.offY, o, d);
      if (planeBarycentrics(o, d, p0, p1, p2, bc))
        dy = (1.0f - bc.x - bc.y) * a + bc.x * b + bc.y * cc - uv;
    }
  }
  glm::vec3 n;
  if (in.normals) {
    n = in.normalMatrix *
        (l.x * in.normals[idx[0]] + l.y * in.normals[idx[1]] + l.z * in.normals[idx[2]]);
  } else {
    const glm::vec3 p0 = in.world[idx[0]];
    n = glm::cross(in.world[idx[1]] - p0, in.world[idx[2]] - p0);
  }
  hit.key = Fragment{c.shader.shade(m, uv, dx, dy, n), hit.t}.key();
}

// The rays through the pixel centres of a tile and of the column right of it and the row
// below, as the tracer makes them: the LOD's neighbouring rays, made once per tile rather than
// twice per textured hit. Six floats a ray (origin, direction), each in its own array.
class TileRays {
 public:
  TileRays(std::vector<float>& store, const TileShading& c, int x0, int y0, int tw, int th)
      : mWidth(tw + 1), mCount(size_t(tw + 1) * size_t(th + 1)) {
    store.resize(6 * mCount);
    mData = store.data();
    for (int gy = 0; gy <= th; ++gy)
      for (int gx = 0; gx <= tw; ++gx) {
        glm::vec3 o, d;
        c.rays.ray(double(x0 + gx) + c.offX, double(y0 + gy) + c.offY, o, d);
        const size_t i = size_t(gy) * size_t(mWidth) + size_t(gx);
        for (int k = 0; k < 3; ++k)
          mData[k * mCount + i] = o[k], mData[(3 + k) * mCount + i] = d[k];
      }
  }
  // The ray at tile-local (gx, gy) into lane j of out (six arrays of a HitLanes).
  void copy(int gx, int gy, float (*out)[embree::HitLanes::kCapacity], int j) const {
    const size_t i = size_t(gy) * size_t(mWidth) + size_t(gx);
    for (int k = 0; k < 6; ++k) out[k][j] = mData[k * mCount + i];
  }

 private:
  int mWidth;
  size_t mCount;
  float* mData;
};

// One material's hits, kCapacity at a time: gathered into lanes, interpolated and shaded a
// vector at a time (the rasterizer's SIMD shading, raster::shadeHits).
void shadeMaterialHits(const TileShading& c, Worker& w, const raster::ShadeMaterial& m,
                       HitRecord* hits, size_t count, const TileRays* tileRays, int tw) {
  const raster::SpanShading& span = m.span;
  if (span.mode == raster::SpanMode::Constant) {
    for (size_t i = 0; i < count; ++i) {
      HitRecord& hit = hits[i];
      hit.key = Fragment{span.constantRgba, hit.t}.key();
    }
    return;
  }
  embree::HitNeeds needs;
  needs.derivatives = span.textured;
  needs.uv = span.textured || span.mode == raster::SpanMode::Uv;
  needs.normals = span.mode == raster::SpanMode::Lit || span.mode == raster::SpanMode::Normal;
  HitBatch& b = *w.batch;
  embree::HitLanes& L = b.lanes;
  constexpr int kCap = embree::HitLanes::kCapacity;
  for (size_t first = 0; first < count; first += kCap) {
    const int n = int(std::min<size_t>(kCap, count - first));
    // The hits' vertices are all over the meshes (the rasterizer read them in its geometry
    // stage): ask for the batch's index lines, then its vertex lines, then read them.
    const uint32_t geom0 = hits[first].geomID;
    bool oneInstance = true;
    for (int j = 0; j < n; ++j) {
      const HitRecord& hit = hits[first + size_t(j)];
      oneInstance &= hit.geomID == geom0;
      __builtin_prefetch(c.instances[hit.geomID].indices + 3 * size_t(hit.primID));
    }
    for (int j = 0; j < n; ++j) {
      const HitRecord& hit = hits[first + size_t(j)];
      const InstanceData& in = c.instances[hit.geomID];
      const uint32_t* idx = in.indices + 3 * size_t(hit.primID);
      for (int k = 0; k < 3; ++k) {
        if (needs.normals && in.normals) __builtin_prefetch(in.normals + idx[k]);
        if (needs.uv && in.uvs) __builtin_prefetch(in.uvs + idx[k]);
        if (needs.derivatives || (needs.normals && !in.normals))
          __builtin_prefetch(in.world + idx[k]);
      }
    }
    L.oneMatrix = oneInstance;
    if (oneInstance)
      for (int col = 0; col < 3; ++col)
        for (int row = 0; row < 3; ++row)
          L.matrix[3 * col + row] = c.instances[geom0].normalMatrix[col][row];
    // A run of hits on one triangle (a packet's rays report it together) reads its vertices
    // once, into tri.
    struct {
      uint32_t geom = ~0u, prim = ~0u;
      bool uvs = false, smooth = false;
      float uv[6] = {}, p[9] = {}, n[9] = {}, m[9] = {};
    } tri;
    for (int j = 0; j < n; ++j) {
      const HitRecord& hit = hits[first + size_t(j)];
      if (hit.geomID != tri.geom || hit.primID != tri.prim) {
        const InstanceData& in = c.instances[hit.geomID];
        const uint32_t* idx = in.indices + 3 * size_t(hit.primID);
        tri.geom = hit.geomID, tri.prim = hit.primID;
        tri.uvs = needs.uv && in.uvs;
        tri.smooth = needs.normals && in.normals;
        if (tri.uvs)
          for (int k = 0; k < 3; ++k)
            tri.uv[2 * k] = in.uvs[idx[k]].x, tri.uv[2 * k + 1] = in.uvs[idx[k]].y;
        if ((needs.derivatives && tri.uvs) || (needs.normals && !tri.smooth))
          for (int k = 0; k < 3; ++k)
            for (int d = 0; d < 3; ++d) tri.p[3 * k + d] = in.world[idx[k]][d];
        if (tri.smooth) {
          for (int k = 0; k < 3; ++k)
            for (int d = 0; d < 3; ++d) tri.n[3 * k + d] = in.normals[idx[k]][d];
          for (int col = 0; col < 3; ++col)
            for (int row = 0; row < 3; ++row) tri.m[3 * col + row] = in.normalMatrix[col][row];
        }
      }
      L.bu[j] = hit.u;
      L.bv[j] = hit.v;
      if (needs.uv) L.hasUv[j] = tri.uvs ? -1 : 0;
      if (needs.normals) L.hasNormals[j] = tri.smooth ? -1 : 0;
      if (tri.uvs)
        for (int k = 0; k < 6; ++k) L.uv[k][j] = tri.uv[k];
      if ((needs.derivatives && tri.uvs) || (needs.normals && !tri.smooth))
        for (int k = 0; k < 9; ++k) L.p[k][j] = tri.p[k];
      if (needs.derivatives && tri.uvs) {
        const int px = int(hit.pixel % uint32_t(tw)), py = int(hit.pixel / uint32_t(tw));
        tileRays->copy(px + 1, py, L.right, j);
        tileRays->copy(px, py + 1, L.down, j);
      }
      if (tri.smooth) {
        for (int k = 0; k < 9; ++k) L.normal[k][j] = tri.n[k];
        if (!oneInstance)
          for (int k = 0; k < 9; ++k) L.m[k][j] = tri.m[k];
      }
    }
    L.n = n;
    embree::interpolateHits(L, needs, b.attributes);
    raster::shadeHits(span, b.attributes, b.rgba);
    for (int j = 0; j < n; ++j) {
      HitRecord& hit = hits[first + size_t(j)];
      hit.key = Fragment{b.rgba[j], hit.t}.key();
    }
  }
}

// Fills in the key of each of the tile's staged hits. SIMD: each material's hits (kept in the
// order Embree reported them) shaded in batches.
void shadeTileHits(const TileShading& c, Worker& w, int x0, int y0, int tw, int th) {
  w.shadedHits += w.staged.size();
  if (!c.simd) {
    w.staged.forEach([&](HitRecord& hit) { shadeHitScalar(c, hit, x0, y0, tw); });
    return;
  }
  std::optional<TileRays> tileRays;
  for (uint32_t slot : w.staged.materials) {
    std::vector<HitRecord>& hits = w.staged.lists[slot];
    const raster::ShadeMaterial& m = c.shader.material(slot);
    if (c.constant) {
      // Visibility only: each hit's key is its material's colour and its depth.
      for (HitRecord& hit : hits) hit.key = Fragment{m.span.constantRgba, hit.t}.key();
    } else if (!m.spanReady) {
      // A texture without levels samples as white in the scalar shader only.
      for (HitRecord& hit : hits) shadeHitScalar(c, hit, x0, y0, tw);
    } else {
      if (m.span.textured && !tileRays) tileRays.emplace(w.rayGrid, c, x0, y0, tw, th);
      shadeMaterialHits(c, w, m, hits.data(), hits.size(), tileRays ? &*tileRays : nullptr, tw);
    }
  }
}

RTCBuildQuality toRtc(EmbreeBuildQuality q) {
  switch (q) {
    case EmbreeBuildQuality::Low: return RTC_BUILD_QUALITY_LOW;
    case EmbreeBuildQuality::High: return RTC_BUILD_QUALITY_HIGH;
    default: return RTC_BUILD_QUALITY_MEDIUM;
  }
}

int workerThreads(int threads) {
  if (threads < 0) throw Error("thread count must be positive");
  return threads > 0 ? threads : tbb::this_task_arena::max_concurrency();
}

}  // namespace

struct EmbreeScene::Impl {
  const Scene* scene = nullptr;
  EmbreeBuildQuality quality = EmbreeBuildQuality::Medium;
  RTCDevice device = nullptr;
  RTCScene rtcScene = nullptr;
  std::vector<InstanceData> instances;
  std::vector<glm::vec3*> vertexBuffers;  // per instance: Embree's, or null (no geometry)
  std::vector<size_t> vertexCounts;
  int buildThreads = 1;
  double buildMs = 0.0;
  uint64_t triangles = 0;
  std::mutex errorMutex;
  std::string error;

  ~Impl() {
    if (rtcScene) rtcReleaseScene(rtcScene);
    if (device) rtcReleaseDevice(device);
  }

  static void onError(void* user, RTCError code, const char* message) {
    auto* self = static_cast<Impl*>(user);
    const std::lock_guard lock(self->errorMutex);
    if (self->error.empty())
      self->error = "Embree error " + std::to_string(int(code)) + ": " + (message ? message : "");
  }
  void check(const char* what) {
    const std::lock_guard lock(errorMutex);
    if (!error.empty()) throw Error(std::string(what) + ": " + error);
  }

  void build();
  void rebuild();
  // The instances' world-space vertices into Embree's buffers, and their normal matrices.
  void transformVertices();
  EmbreeResult render(const View& view, const EmbreeOptions& options) const;
};

void EmbreeScene::Impl::transformVertices() {
  tbb::parallel_for(size_t(0), vertexBuffers.size(), [&](size_t i) {
    if (!vertexBuffers[i]) return;
    const Instance& inst = scene->instances[i];
    const Mesh& mesh = scene->meshes[inst.mesh];
    for (size_t v = 0; v < mesh.positions.size(); ++v)
      vertexBuffers[i][v] = glm::vec3(inst.transform * glm::vec4(mesh.positions[v], 1.0f));
    instances[i].normalMatrix = glm::transpose(glm::inverse(glm::mat3(inst.transform)));
  });
}

void EmbreeScene::Impl::build() {
  // The device (ISA detection, thread set-up) is made once per program in practice: untimed.
  device = rtcNewDevice(nullptr);
  if (!device)
    throw Error("cannot create an Embree device (error " +
                std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
  rtcSetDeviceErrorFunction(device, &Impl::onError, this);
  const auto start = Clock::now();
  rtcScene = rtcNewScene(device);
  // ROBUST: watertight traversal, so no hit is lost on shared edges between triangles; the
  // context filter flag is what lets the per-ray context carry the collecting callback.
  rtcSetSceneFlags(rtcScene,
                   RTCSceneFlags(RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION));
  rtcSetSceneBuildQuality(rtcScene, toRtc(quality));

  // One Embree geometry per instance, in world space: one flat BVH over everything traces
  // faster than instancing, and the scenes' instanced meshes are small.
  instances.assign(scene->instances.size(), InstanceData{});
  std::vector<RTCGeometry> geometries(scene->instances.size(), nullptr);
  vertexBuffers.assign(scene->instances.size(), nullptr);
  vertexCounts.assign(scene->instances.size(), 0);
  for (size_t i = 0; i < scene->instances.size(); ++i) {
    const Instance& inst = scene->instances[i];
    const Mesh& mesh = scene->meshes[inst.mesh];
    const size_t tris = mesh.triangleCount();
    if (tris == 0 || mesh.positions.empty()) continue;
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetGeometryBuildQuality(g, toRtc(quality));
    vertexBuffers[i] = static_cast<glm::vec3*>(rtcSetNewGeometryBuffer(
        g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, sizeof(glm::vec3), mesh.positions.size()));
    vertexCounts[i] = mesh.positions.size();
    // The scene outlives this object (documented), so Embree may read its indices in place.
    rtcSetSharedGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, mesh.indices.data(),
                               0, 3 * sizeof(uint32_t), tris);
    geometries[i] = g;
    InstanceData& d = instances[i];
    d.world = vertexBuffers[i];
    d.indices = mesh.indices.data();
    d.normals = mesh.normals.empty() ? nullptr : mesh.normals.data();
    d.uvs = mesh.uvs.empty() ? nullptr : mesh.uvs.data();
    d.material = inst.material.value_or(mesh.material);
    triangles += tris;
  }
  check("setting up the Embree geometry");

  tbb::task_arena arena(buildThreads);
  arena.execute([&] {
    transformVertices();
    for (size_t i = 0; i < geometries.size(); ++i) {
      if (!geometries[i]) continue;
      rtcCommitGeometry(geometries[i]);
      rtcAttachGeometryByID(rtcScene, geometries[i], unsigned(i));
      rtcReleaseGeometry(geometries[i]);  // the scene keeps its own reference
    }
    rtcCommitScene(rtcScene);
  });
  check("building the Embree BVH");
  buildMs = msSince(start);
}

void EmbreeScene::Impl::rebuild() {
  if (scene->instances.size() != vertexBuffers.size())
    throw Error(
        "rebuilding the Embree BVH: the scene's instance count changed (a dynamic scene "
        "moves vertices; build a new EmbreeScene for new geometry)");
  for (size_t i = 0; i < vertexBuffers.size(); ++i) {
    if (vertexBuffers[i] &&
        scene->meshes[scene->instances[i].mesh].positions.size() != vertexCounts[i])
      throw Error("rebuilding the Embree BVH: instance " + std::to_string(i) +
                  "'s mesh changed its vertex count (a dynamic scene moves vertices; build a new "
                  "EmbreeScene for new geometry)");
  }
  const auto start = Clock::now();
  tbb::task_arena arena(buildThreads);
  arena.execute([&] {
    transformVertices();
    for (size_t i = 0; i < vertexBuffers.size(); ++i) {
      if (!vertexBuffers[i]) continue;
      RTCGeometry g = rtcGetGeometry(rtcScene, unsigned(i));
      rtcUpdateGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0);
      rtcCommitGeometry(g);
    }
    rtcCommitScene(rtcScene);
  });
  check("rebuilding the Embree BVH");
  buildMs = msSince(start);
}

EmbreeResult EmbreeScene::Impl::render(const View& view, const EmbreeOptions& options) const {
  const int width = options.width, height = options.height;
  if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
    throw Error("image size " + std::to_string(width) + "x" + std::to_string(height) +
                " is out of range (1 to 16384 per side)");
  if (options.earlyExitVisibility > 0.0f && options.op == CompositeOperator::Over)
    throw Error("early exit needs the under operator (front to back)");
  if (options.earlyExitVisibility < 0.0f || options.earlyExitVisibility >= 1.0f)
    throw Error("early-exit visibility must be in [0, 1)");
  const int threads = workerThreads(options.threads);

  EmbreeResult result;
  result.image = Image(width, height, scene->background);
  result.hitCounts.assign(size_t(width) * size_t(height), 0);
  result.stats.buildMs = buildMs;
  result.stats.triangles = triangles;

  if (options.lensPoint != glm::vec2(0.0f) &&
      (view.camera.projection != Projection::Perspective || !(options.lensFocus > 0.0f)))
    throw Error("a lens sample needs a perspective view and a positive focus distance");
  glm::mat4 viewMatrix = view.camera.viewMatrix();
  glm::mat4 projection = view.camera.projectionMatrix(float(width) / float(height));
  lensCamera(options.lensPoint, options.lensFocus, viewMatrix, projection);
  const RayGenerator rays(view.camera, viewMatrix, projection, width, height);
  const EdgeRule edgeRule(projection * viewMatrix, width, height);
  const raster::FragmentShader shader(*scene, options.shading);
  // Each instance's material as the shader resolves it (out of range: the first).
  const uint32_t materials = uint32_t(std::max<size_t>(1, scene->materials.size()));
  std::vector<uint32_t> materialSlot(instances.size());
  for (size_t i = 0; i < instances.size(); ++i)
    materialSlot[i] = instances[i].material < materials ? instances[i].material : 0;
  const glm::vec4 background = scene->background;
  const bool high = quality == EmbreeBuildQuality::High;
  const double offX = options.sampleOffset.x, offY = options.sampleOffset.y;
  const TileShading shading{shader,
                            instances.data(),
                            rays,
                            offX,
                            offY,
                            options.simdShading,
                            options.shading == Shading::Constant};
  const int tilesX = (width + kTile - 1) / kTile;
  const int tilesY = (height + kTile - 1) / kTile;
  const size_t tiles = size_t(tilesX) * size_t(tilesY);
  // Sorted keys of each tile, kept only for the deep image.
  std::vector<std::vector<uint64_t>> tileKeys(options.keepDeepImage ? tiles : 0);
  tbb::enumerable_thread_specific<Worker> workers;
  std::atomic<size_t> done{0};

  const auto start = Clock::now();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<size_t>(0, tiles, 1),
        [&](const tbb::blocked_range<size_t>& range) {
          Worker& w = workers.local();
          CollectContext ctx;
          rtcInitIntersectContext(&ctx.base);
          ctx.base.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;  // primary rays of one tile
          ctx.base.filter = &collectHit;
          if (w.staged.lists.size() < materials) w.staged.lists.resize(materials);
          w.staged.slot = materialSlot.data();
          ctx.hits = &w.staged;
          ctx.instances = instances.data();
          ctx.cull = options.cull;
          for (size_t tile = range.begin(); tile != range.end(); ++tile) {
            const int x0 = int(tile % size_t(tilesX)) * kTile;
            const int y0 = int(tile / size_t(tilesX)) * kTile;
            const int x1 = std::min(x0 + kTile, width), y1 = std::min(y0 + kTile, height);
            const int tw = x1 - x0;
            const size_t pixels = size_t(tw) * size_t(y1 - y0);

            auto t = Clock::now();
            w.staged.clear();
            if (options.packets) {
              // 4x4 pixels a packet: coherent primary rays share their traversal steps.
              for (int by = y0; by < y1; by += 4) {
                for (int bx = x0; bx < x1; bx += 4) {
                  alignas(64) int valid[16];
                  alignas(64) RTCRayHit16 rh;
                  for (int lane = 0; lane < 16; ++lane) {
                    const int x = bx + (lane & 3), y = by + (lane >> 2);
                    glm::vec3 o(0.0f), d(0.0f, 0.0f, -1.0f);
                    valid[lane] = x < x1 && y < y1 ? -1 : 0;
                    if (valid[lane]) rays.ray(x + offX, y + offY, o, d);
                    rh.ray.org_x[lane] = o.x, rh.ray.org_y[lane] = o.y, rh.ray.org_z[lane] = o.z;
                    rh.ray.dir_x[lane] = d.x, rh.ray.dir_y[lane] = d.y, rh.ray.dir_z[lane] = d.z;
                    // A lane past the edge: no pixel, and an empty interval (tnear > tfar).
                    rh.ray.tnear[lane] = valid[lane] ? rays.nearPlane() : 1.0f;
                    rh.ray.tfar[lane] = valid[lane] ? rays.farPlane() : 0.0f;
                    rh.ray.time[lane] = 0.0f;
                    rh.ray.mask[lane] = ~0u;
                    rh.ray.id[lane] = valid[lane] ? uint32_t((y - y0) * tw + (x - x0)) : kNoPixel;
                    rh.ray.flags[lane] = 0;
                    rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
                    rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
                  }
                  rtcIntersect16(valid, rtcScene, &ctx.base, &rh);
                }
              }
            } else {
              for (int y = y0; y < y1; ++y) {
                for (int x = x0; x < x1; ++x) {
                  glm::vec3 o, d;
                  rays.ray(x + offX, y + offY, o, d);
                  RTCRayHit rh;
                  rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
                  rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
                  rh.ray.tnear = rays.nearPlane();
                  rh.ray.tfar = rays.farPlane();
                  rh.ray.time = 0.0f;
                  rh.ray.mask = ~0u;
                  rh.ray.id = uint32_t((y - y0) * tw + (x - x0));
                  rh.ray.flags = 0;
                  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
                  rtcIntersect1(rtcScene, &ctx.base, &rh);
                }
              }
            }
            w.traceMs += msSince(t);

            t = Clock::now();
            const double cpu = threadCpuMs();
            shadeTileHits(shading, w, x0, y0, tw, y1 - y0);
            w.shadeCpuMs += threadCpuMs() - cpu;
            w.shadeMs += msSince(t);

            // Each pixel's hits together (a counting sort by pixel), the clean-ups that need a
            // whole pixel (duplicates from spatial splits, shared edges), then each pixel's
            // keys sorted.
            t = Clock::now();
            w.ends.assign(pixels, 0);
            w.staged.forEach([&](const HitRecord& hit) { ++w.ends[hit.pixel]; });
            uint32_t sum = 0;
            for (uint32_t& e : w.ends) sum += std::exchange(e, sum);  // now: first of each
            w.hits.resize(sum);  // then ends: one past each pixel's last
            w.staged.forEach([&](const HitRecord& hit) { w.hits[w.ends[hit.pixel]++] = hit; });
            w.keys.resize(w.hits.size());
            size_t out = 0, from = 0;
            for (size_t p = 0; p < pixels; ++p) {
              const size_t end = w.ends[p];
              HitRecord* seg = w.hits.data() + from;
              size_t n = end - from;
              if (high) n = removeDuplicateHits(seg, n);
              n = resolveSharedEdges(seg, n, instances.data(), edgeRule,
                                     x0 + int(p % size_t(tw)) + offX,
                                     y0 + int(p / size_t(tw)) + offY, w.edgeScratch);
              uint64_t* keys = w.keys.data() + out;
              for (size_t i = 0; i < n; ++i) keys[i] = seg[i].key;
              std::sort(keys, keys + n);
              out += n;
              w.ends[p] = uint32_t(out);
              from = end;
            }
            w.keys.resize(out);
            w.sortMs += msSince(t);

            t = Clock::now();
            {
              // `over` blends sixteen pixels side by side, as the rasterizer's RBS-G does.
              resolve::CompositeBatch batch(background);
              uint32_t begin = 0;
              for (int y = y0; y < y1; ++y) {
                for (int x = x0; x < x1; ++x) {
                  const size_t p = size_t(y - y0) * size_t(tw) + size_t(x - x0);
                  const uint32_t end = w.ends[p];
                  const uint64_t* k = w.keys.data();
                  const size_t pixel = size_t(y) * size_t(width) + size_t(x);
                  if (options.op == CompositeOperator::Over) {
                    batch.add(k + begin, end - begin, &result.image.pixels[pixel]);
                  } else {
                    UnderAccumulator acc;
                    for (uint32_t i = begin; i < end; ++i) {
                      acc.add(uint32_t(k[i]));
                      if (acc.visibility < options.earlyExitVisibility) break;
                    }
                    result.image.pixels[pixel] = acc.finish(background);
                  }
                  result.hitCounts[pixel] = end - begin;
                  w.maxHits = std::max(w.maxHits, end - begin);
                  begin = end;
                }
              }
            }
            w.compositeMs += msSince(t);
            w.totalHits += w.keys.size();
            if (options.keepDeepImage) tileKeys[tile] = w.keys;
            const size_t finished = ++done;
            if (options.progress) options.progress(double(finished) / double(tiles));
          }
        },
        tbb::simple_partitioner());
  });
  EmbreeStats& s = result.stats;
  s.renderMs = msSince(start);
  for (const Worker& w : workers) {
    s.traceMs += w.traceMs;
    s.shadeMs += w.shadeMs;
    s.shadeCpuMs += w.shadeCpuMs;
    s.sortMs += w.sortMs;
    s.compositeMs += w.compositeMs;
    s.totalHits += w.totalHits;
    s.shadedHits += w.shadedHits;
    s.maxHitsPerPixel = std::max(s.maxHitsPerPixel, w.maxHits);
    ++s.workers;
  }
  if (s.workers > 1) {
    const double n = double(s.workers);
    s.traceMs /= n, s.shadeMs /= n, s.sortMs /= n, s.compositeMs /= n;
  }

  if (options.keepDeepImage) {
    std::vector<uint64_t> offsets(result.hitCounts.size() + 1, 0);
    for (size_t p = 0; p < result.hitCounts.size(); ++p)
      offsets[p + 1] = offsets[p] + result.hitCounts[p];
    std::vector<Fragment> fragments(offsets.back());
    tbb::parallel_for(size_t(0), tiles, [&](size_t tile) {
      const int x0 = int(tile % size_t(tilesX)) * kTile;
      const int y0 = int(tile / size_t(tilesX)) * kTile;
      const int x1 = std::min(x0 + kTile, width), y1 = std::min(y0 + kTile, height);
      size_t k = 0;
      for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x) {
          const size_t pixel = size_t(y) * size_t(width) + size_t(x);
          for (uint64_t f = offsets[pixel]; f < offsets[pixel + 1]; ++f)
            fragments[f] = Fragment::fromKey(tileKeys[tile][k++]);
        }
    });
    result.deep.emplace(width, height, std::move(offsets), std::move(fragments));
  }
  return result;
}

EmbreeScene::EmbreeScene(const Scene& scene, EmbreeBuildQuality quality, int threads)
    : mImpl(std::make_unique<Impl>()) {
  mImpl->scene = &scene;
  mImpl->quality = quality;
  mImpl->buildThreads = workerThreads(threads);
  mImpl->build();
}

EmbreeScene::~EmbreeScene() = default;

double EmbreeScene::buildMs() const {
  return mImpl->buildMs;
}

double EmbreeScene::rebuild() {
  mImpl->rebuild();
  return mImpl->buildMs;
}

uint64_t EmbreeScene::triangleCount() const {
  return mImpl->triangles;
}

EmbreeResult EmbreeScene::render(const View& view, const EmbreeOptions& options) const {
  return mImpl->render(view, options);
}

EmbreeResult renderEmbree(const Scene& scene, const View& view, const EmbreeOptions& options) {
  const EmbreeScene embree(scene, options.buildQuality, options.threads);
  return embree.render(view, options);
}

const char* toString(EmbreeBuildQuality quality) {
  switch (quality) {
    case EmbreeBuildQuality::Low: return "low";
    case EmbreeBuildQuality::Medium: return "medium";
    case EmbreeBuildQuality::High: return "high";
  }
  return "?";
}

}  // namespace deepimage
