#include "sampling/TileSweep.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>

namespace deepimage::sampling {
namespace {

struct TileQueues {
  const GeometricDeepImage& deep;
  // Each fragment's eye-space position and normal, worked out once per image by connectTiles;
  // null: work them out here.
  const glm::vec3* positions;
  const glm::vec3* normals;
  int x0, y0;
  std::array<uint64_t, 4> next{};  // A_n: the first fragment not yet in a group
  std::array<uint64_t, 4> end{};   // one past the pixel's last fragment; next == end: empty

  bool hasA(int n) const { return next[size_t(n)] < end[size_t(n)]; }
  bool hasB(int n) const { return next[size_t(n)] + 1 < end[size_t(n)]; }
  uint64_t a(int n) const { return next[size_t(n)]; }
  uint64_t b(int n) const { return next[size_t(n)] + 1; }

  ConnectEnd at(uint64_t fragment, int slot) const {
    if (positions) return {positions[fragment], normals[fragment]};
    return {deep.position(fragment, x0 + kSlotDx[slot], y0 + kSlotDy[slot]), deep.normal(fragment)};
  }
  float connect(uint64_t f, int fs, uint64_t g, int gs, const ConnectParams& p) const {
    const std::vector<Fragment>& frags = deep.image.fragments();
    const float depth = 0.5f * (frags[f].depth + frags[g].depth);
    const float unit = p.unitPixels * deep.camera.pixelSize(depth);
    return connectValue(p.method, p.k, at(f, fs), at(g, gs), unit);
  }
};

}  // namespace

static void sweep(const GeometricDeepImage& deep, const glm::vec3* positions,
                  const glm::vec3* normals, int x0, int y0, const ConnectParams& params,
                  std::vector<FragmentGroup>& out) {
  TileQueues q{deep, positions, normals, x0, y0};
  const DeepImage& image = deep.image;
  for (int n = 0; n < 4; ++n) {
    const int x = x0 + kSlotDx[n], y = y0 + kSlotDy[n];
    if (x < 0 || y < 0 || x >= image.width() || y >= image.height()) continue;
    const size_t p = size_t(y) * size_t(image.width()) + size_t(x);
    q.next[size_t(n)] = image.offsets()[p];
    q.end[size_t(n)] = image.offsets()[p + 1];
  }
  const std::vector<Fragment>& frags = image.fragments();
  for (;;) {
    // A_T: the closest fragment at the heads of the queues (ties by key, then slot).
    int t = -1;
    for (int n = 0; n < 4; ++n)
      if (q.hasA(n) && (t < 0 || frags[q.a(n)].key() < frags[q.a(t)].key())) t = n;
    if (t < 0) break;
    FragmentGroup g;
    g.slot[0] = uint8_t(t);
    g.fragment[0] = q.a(t);
    g.size = 1;
    for (int n = 0; n < 4; ++n) {
      if (n == t || !q.hasA(n)) continue;
      const float v = q.connect(q.a(t), t, q.a(n), n, params);
      if (!(v < params.c)) continue;
      // Fig 7.13: B_T connects better to A_n, so A_n waits for the next step.
      if (q.hasB(t) && q.connect(q.b(t), t, q.a(n), n, params) < v) continue;
      g.slot[g.size] = uint8_t(n);
      g.fragment[g.size] = q.a(n);
      ++g.size;
    }
    out.push_back(g);

    // Fig 7.14: two pixels whose front fragments connect across the silhouette-side edge of
    // the tile (a: a group of two on an edge; b: the diagonal of a group of three), and whose
    // next fragments close the surface behind them.
    int i = -1, j = -1;
    if (g.size == 2 && !diagonalSlots(g.slot[0], g.slot[1])) {
      i = g.slot[0];
      j = g.slot[1];
    } else if (g.size == 3) {
      for (int u = 0; u < 3; ++u)
        for (int v = u + 1; v < 3; ++v)
          if (diagonalSlots(g.slot[u], g.slot[v])) {
            i = g.slot[u];
            j = g.slot[v];
          }
    }
    if (i >= 0 && q.hasB(i) && q.hasB(j) && q.connect(q.a(i), i, q.b(i), i, params) < params.c &&
        q.connect(q.a(j), j, q.b(j), j, params) < params.c) {
      FragmentGroup s;
      s.kind = FragmentGroup::Kind::Silhouette;
      s.size = 4;
      const int slots[4] = {i, j, j, i};
      const uint64_t members[4] = {q.a(i), q.a(j), q.b(j), q.b(i)};
      for (int m = 0; m < 4; ++m) {
        s.slot[m] = uint8_t(slots[m]);
        s.fragment[m] = members[m];
      }
      out.push_back(s);
    }
    // Advance every queue that gave a member: B_n moves up to A_n.
    for (int m = 0; m < g.size; ++m) ++q.next[g.slot[m]];
  }
}

void sweepTile(const GeometricDeepImage& deep, int x0, int y0, const ConnectParams& params,
               std::vector<FragmentGroup>& out) {
  sweep(deep, nullptr, nullptr, x0, y0, params, out);
}

void sweepTile(const GeometricDeepImage& deep, const glm::vec3* positions, const glm::vec3* normals,
               int x0, int y0, const ConnectParams& params, std::vector<FragmentGroup>& out) {
  sweep(deep, positions, normals, x0, y0, params, out);
}

Connectivity connectTiles(const GeometricDeepImage& deep, TileMode mode,
                          const ConnectParams& params) {
  Connectivity c;
  c.mode = mode;
  const int w = deep.image.width(), h = deep.image.height();
  if (mode == TileMode::Separate) {
    c.tilesX = (w + 1) / 2;
    c.tilesY = (h + 1) / 2;
  } else {
    c.tilesX = std::max(1, w - 1);
    c.tilesY = std::max(1, h - 1);
  }
  if (w == 0 || h == 0) {
    c.tilesX = c.tilesY = 0;
    return c;
  }
  // Each fragment meets up to four tiles and several connect tests in each: its position and
  // normal are worked out once, rows of pixels in parallel.
  const DeepImage& image = deep.image;
  std::vector<glm::vec3> positions(image.fragments().size()), normals(positions.size());
  tbb::parallel_for(0, h, [&](int y) {
    for (int x = 0; x < w; ++x) {
      const size_t p = size_t(y) * size_t(w) + size_t(x);
      for (uint64_t f = image.offsets()[p]; f < image.offsets()[p + 1]; ++f) {
        positions[f] = deep.position(f, x, y);
        normals[f] = deep.normal(f);
      }
    }
  });
  std::vector<std::vector<FragmentGroup>> rows(size_t(c.tilesY));
  std::vector<std::vector<uint32_t>> rowCounts(size_t(c.tilesY));
  tbb::parallel_for(0, c.tilesY, [&](int ty) {
    std::vector<FragmentGroup>& row = rows[size_t(ty)];
    for (int tx = 0; tx < c.tilesX; ++tx) {
      const size_t before = row.size();
      sweep(deep, positions.data(), normals.data(), c.tileOriginX(tx), c.tileOriginY(ty), params,
            row);
      rowCounts[size_t(ty)].push_back(uint32_t(row.size() - before));
    }
  });
  c.tileOffsets.reserve(c.tileCount() + 1);
  for (int ty = 0; ty < c.tilesY; ++ty) {
    for (uint32_t n : rowCounts[size_t(ty)]) c.tileOffsets.push_back(c.tileOffsets.back() + n);
    c.groups.insert(c.groups.end(), rows[size_t(ty)].begin(), rows[size_t(ty)].end());
  }
  return c;
}

}  // namespace deepimage::sampling
