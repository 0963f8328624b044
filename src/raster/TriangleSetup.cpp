#include "raster/TriangleSetup.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "raster/Clipper.h"

namespace deepimage::raster {
namespace {

constexpr uint32_t kChunkTriangles = 4096;

struct Chunk {
  uint32_t instance;
  uint32_t firstTriangle;
  uint32_t triangleCount;
};

struct Viewport {
  float width, height;
  float guardX, guardY;  // guard band as a multiple of the viewport's half extent
};

// Snaps a clipped polygon vertex to fixed-point window coordinates (y down).
void toWindow(const Viewport& vp, const ClipVertex& v, int32_t& x, int32_t& y, float& invW) {
  invW = 1.0f / v.clip.w;
  const float ndcX = v.clip.x * invW;
  const float ndcY = v.clip.y * invW;
  const float wx = (ndcX * 0.5f + 0.5f) * vp.width;
  const float wy = (0.5f - ndcY * 0.5f) * vp.height;
  x = int32_t(std::lround(wx * float(kSubPixel)));
  y = int32_t(std::lround(wy * float(kSubPixel)));
}

bool isTopLeft(int32_t dx, int32_t dy) {
  // With edges oriented so the interior is on the positive side in y-down coordinates, a top
  // edge runs in +x and a left edge runs in -y.
  return (dy == 0 && dx > 0) || dy < 0;
}

// Appends one triangle of a clipped polygon to out; appends nothing and returns false when it
// covers no pixel centre candidate (degenerate or outside the viewport). Written in place:
// building it aside and copying it in was a third of the set-up.
bool setupTriangle(const Viewport& vp, const ClipVertex* v[3], uint32_t material, CullMode cull,
                   std::vector<SetupTriangle>& out, std::vector<uint32_t>& tiles) {
  int32_t x[3], y[3];
  float invW[3];
  for (int i = 0; i < 3; ++i) toWindow(vp, *v[i], x[i], y[i], invW[i]);
  const int64_t area =
      int64_t(x[1] - x[0]) * int64_t(y[2] - y[0]) - int64_t(y[1] - y[0]) * int64_t(x[2] - x[0]);
  if (area == 0) return false;
  // GL's counter-clockwise front faces have negative area once y points down.
  const bool frontFacing = area < 0;
  if ((cull == CullMode::Back && !frontFacing) || (cull == CullMode::Front && frontFacing))
    return false;
  const int32_t loX = std::min({x[0], x[1], x[2]});
  const int32_t hiX = std::max({x[0], x[1], x[2]});
  const int32_t loY = std::min({y[0], y[1], y[2]});
  const int32_t hiY = std::max({y[0], y[1], y[2]});
  // Pixel p is a candidate when its centre, p * kSubPixel + kSubPixel / 2, lies inside the
  // snapped bounds.
  // An arithmetic shift divides by kSubPixel rounding down, negative values included.
  auto ceilDiv = [](int32_t a) { return (a >> kSubPixelBits) + 1; };
  auto floorDiv = [](int32_t a) { return a >> kSubPixelBits; };
  const int32_t half = kSubPixel / 2;
  const int32_t minX = std::max(0, ceilDiv(loX - half - 1));
  const int32_t minY = std::max(0, ceilDiv(loY - half - 1));
  const int32_t maxX = std::min(int32_t(vp.width) - 1, floorDiv(hiX - half));
  const int32_t maxY = std::min(int32_t(vp.height) - 1, floorDiv(hiY - half));
  if (minX > maxX || minY > maxY) return false;

  SetupTriangle& t = out.emplace_back();
  int order[3] = {0, 1, 2};
  if (area < 0) std::swap(order[1], order[2]);
  for (int i = 0; i < 3; ++i) {
    const int k = order[i];
    t.x[i] = x[k];
    t.y[i] = y[k];
    t.invW[i] = invW[k];
    t.eyeDepth[i] = v[k]->eyeDepth;
    t.uv[i] = v[k]->uv;
    t.normal[i] = v[k]->normal;
  }
  t.material = material;
  for (int i = 0; i < 3; ++i) {
    const int a = (i + 1) % 3, b = (i + 2) % 3;
    t.edgeBias[i] = isTopLeft(t.x[b] - t.x[a], t.y[b] - t.y[a]) ? 0 : 1;
  }
  // Below 2^15: image sides are at most 16384 pixels (Rasterizer.cpp).
  t.minX = int16_t(minX), t.minY = int16_t(minY), t.maxX = int16_t(maxX), t.maxY = int16_t(maxY);
  tiles.push_back(uint32_t(minX / kTileSize) | uint32_t(maxX / kTileSize) << 8 |
                  uint32_t(minY / kTileSize) << 16 | uint32_t(maxY / kTileSize) << 24);
  return true;
}

void processChunk(const Scene& scene, const glm::mat4& viewProj, const glm::mat4& view,
                  const Viewport& vp, CullMode cull, const Chunk& chunk,
                  std::vector<SetupTriangle>& triangles, std::vector<uint32_t>& tiles,
                  GeometryStats& stats) {
  const Instance& inst = scene.instances[chunk.instance];
  const Mesh& mesh = scene.meshes[inst.mesh];
  const uint32_t material = inst.material.value_or(mesh.material);
  const glm::mat4 modelViewProj = viewProj * inst.transform;
  const glm::mat4 modelView = view * inst.transform;
  const glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(inst.transform)));
  const bool hasNormals = !mesh.normals.empty();
  const bool hasUvs = !mesh.uvs.empty();
  triangles.clear();
  triangles.reserve(chunk.triangleCount);
  tiles.clear();
  tiles.reserve(chunk.triangleCount);

  for (uint32_t tri = chunk.firstTriangle; tri < chunk.firstTriangle + chunk.triangleCount; ++tri) {
    ++stats.submitted;
    // Position first: nearly half the power plant's triangles lie outside the view, and
    // they need nothing else.
    ClipVertex cv[3];
    uint32_t index[3];
    glm::vec4 p[3];
    for (int i = 0; i < 3; ++i) {
      index[i] = mesh.indices[3 * size_t(tri) + size_t(i)];
      p[i] = glm::vec4(mesh.positions[index[i]], 1.0f);
      cv[i].clip = modelViewProj * p[i];
    }
    // Reject against the viewport, clip only against near, far and the guard band.
    if (outcode(cv[0].clip, 1.0f, 1.0f) & outcode(cv[1].clip, 1.0f, 1.0f) &
        outcode(cv[2].clip, 1.0f, 1.0f)) {
      ++stats.rejected;
      continue;
    }
    for (int i = 0; i < 3; ++i) {
      // Only the z row of the model-view transform, summed in the order glm's mat4 * vec4
      // sums: (c0 x + c1 y) + (c2 z + c3 w).
      cv[i].eyeDepth = -((modelView[0][2] * p[i].x + modelView[1][2] * p[i].y) +
                         (modelView[2][2] * p[i].z + modelView[3][2] * p[i].w));
      cv[i].uv = hasUvs ? mesh.uvs[index[i]] : glm::vec2(0.0f);
      if (hasNormals) cv[i].normal = normalMatrix * mesh.normals[index[i]];
    }
    if (!hasNormals) {
      glm::vec3 world[3];
      for (int i = 0; i < 3; ++i) world[i] = glm::vec3(inst.transform * p[i]);
      const glm::vec3 n = glm::cross(world[1] - world[0], world[2] - world[0]);
      const float len = glm::length(n);
      const glm::vec3 flat = len > 0.0f ? n / len : glm::vec3(0.0f, 0.0f, 1.0f);
      for (auto& c : cv) c.normal = flat;
    }
    const uint32_t needClip = outcode(cv[0].clip, vp.guardX, vp.guardY) |
                              outcode(cv[1].clip, vp.guardX, vp.guardY) |
                              outcode(cv[2].clip, vp.guardX, vp.guardY);
    ClipVertex poly[kMaxClipVertices];
    int count = 3;
    if (needClip) {
      ++stats.clipped;
      count = clipTriangle(cv, needClip, vp.guardX, vp.guardY, poly);
    } else {
      poly[0] = cv[0], poly[1] = cv[1], poly[2] = cv[2];
    }
    bool emitted = false;
    for (int i = 1; i + 1 < count; ++i) {
      const ClipVertex* fan[3] = {&poly[0], &poly[i], &poly[i + 1]};
      if (setupTriangle(vp, fan, material, cull, triangles, tiles)) emitted = true;
    }
    if (!emitted) ++stats.rejected;
  }
}

}  // namespace

void setupGeometry(const Scene& scene, const View& view, int width, int height, CullMode cull,
                   Geometry& g) {
  g.width = width;
  g.height = height;
  g.tilesX = (width + kTileSize - 1) / kTileSize;
  g.tilesY = (height + kTileSize - 1) / kTileSize;

  const Viewport vp{float(width), float(height), 2.0f * kGuardBandPixels / float(width),
                    2.0f * kGuardBandPixels / float(height)};
  const glm::mat4 viewMatrix = view.camera.viewMatrix();
  const glm::mat4 viewProj =
      view.camera.projectionMatrix(float(width) / float(height)) * viewMatrix;

  std::vector<Chunk> chunks;
  for (uint32_t i = 0; i < scene.instances.size(); ++i) {
    const uint32_t n = uint32_t(scene.meshes[scene.instances[i].mesh].triangleCount());
    for (uint32_t first = 0; first < n; first += kChunkTriangles)
      chunks.push_back({i, first, std::min(kChunkTriangles, n - first)});
  }
  // Chunks beyond this frame's count keep their memory for a later frame that needs them.
  if (g.chunks.size() < chunks.size()) {
    g.chunks.resize(chunks.size());
    g.chunkTiles.resize(chunks.size());
  }
  std::vector<GeometryStats> chunkStats(chunks.size());
  tbb::parallel_for(size_t(0), chunks.size(), [&](size_t c) {
    processChunk(scene, viewProj, viewMatrix, vp, cull, chunks[c], g.chunks[c], g.chunkTiles[c],
                 chunkStats[c]);
  });
  for (size_t c = chunks.size(); c < g.chunks.size(); ++c)
    g.chunks[c].clear(), g.chunkTiles[c].clear();

  g.stats = {};
  g.triangleCount = 0;
  for (size_t c = 0; c < chunks.size(); ++c) {
    g.stats.submitted += chunkStats[c].submitted;
    g.stats.rejected += chunkStats[c].rejected;
    g.stats.clipped += chunkStats[c].clipped;
    g.triangleCount += g.chunks[c].size();
  }

  // Binning in primitive order keeps every tile's list in submission order, which is what
  // makes each pixel's fragment order independent of the thread count. In parallel over
  // groups of chunks: count each group's triangles per tile, turn the counts into each
  // group's place in each bin, then fill the places. (Serial push_back was up to half of the
  // set-up.)
  const size_t tiles = size_t(g.tilesX) * size_t(g.tilesY);
  const size_t groups = std::min<size_t>(chunks.size(), 64);
  auto groupChunks = [&](size_t group) {
    return std::pair(group * chunks.size() / groups, (group + 1) * chunks.size() / groups);
  };
  auto forEachTile = [&](uint32_t packed, auto&& f) {
    const size_t tx0 = packed & 0xff, tx1 = packed >> 8 & 0xff;
    const size_t ty0 = packed >> 16 & 0xff, ty1 = packed >> 24;
    for (size_t ty = ty0; ty <= ty1; ++ty)
      for (size_t tx = tx0; tx <= tx1; ++tx) f(ty * size_t(g.tilesX) + tx);
  };
  std::vector<uint32_t>& places = g.places;  // [group][tile]
  places.assign(groups * tiles, 0);
  tbb::parallel_for(size_t(0), groups, [&](size_t group) {
    uint32_t* counts = places.data() + group * tiles;
    const auto [begin, end] = groupChunks(group);
    for (size_t c = begin; c < end; ++c)
      for (uint32_t packed : g.chunkTiles[c])
        forEachTile(packed, [&](size_t tile) { ++counts[tile]; });
  });
  g.bins.resize(tiles);
  tbb::parallel_for(size_t(0), tiles, [&](size_t tile) {
    uint32_t total = 0;
    for (size_t group = 0; group < groups; ++group)
      total += std::exchange(places[group * tiles + tile], total);
    g.bins[tile].resize(total);
  });
  tbb::parallel_for(size_t(0), groups, [&](size_t group) {
    uint32_t* next = places.data() + group * tiles;
    const auto [begin, end] = groupChunks(group);
    for (size_t c = begin; c < end; ++c) {
      const SetupTriangle* triangles = g.chunks[c].data();
      const std::vector<uint32_t>& packed = g.chunkTiles[c];
      for (size_t i = 0; i < packed.size(); ++i)
        forEachTile(packed[i], [&](size_t tile) { g.bins[tile][next[tile]++] = triangles + i; });
    }
  });
}

}  // namespace deepimage::raster
