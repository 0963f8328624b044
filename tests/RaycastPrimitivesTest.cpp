// The raycasting core of thesis 7.5: ray-triangle, ray-quad and exact ray-bilinear-patch
// intersection, Amanatides-Woo through the pixel prisms of both projections, and the separable
// distance transform and leaps of the space-leaping grid.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>

#include "sampling/RayPrimitives.h"
#include "sampling/SpaceLeaping.h"

namespace deepimage::sampling {
namespace {

glm::vec3 patchPoint(glm::vec3 p00, glm::vec3 p10, glm::vec3 p01, glm::vec3 p11, float u, float v) {
  return (1 - u) * (1 - v) * p00 + u * (1 - v) * p10 + (1 - u) * v * p01 + u * v * p11;
}

TEST(RayPrimitives, TriangleHitGivesBarycentrics) {
  const glm::vec3 a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  const Ray ray{{0.5f, 0.25f, 5.0f}, {0, 0, -1}};
  const auto hit = intersectTriangle(ray, a, b, c, 0.0f, 100.0f);
  ASSERT_TRUE(hit);
  EXPECT_FLOAT_EQ(hit->t, 5.0f);
  EXPECT_FLOAT_EQ(hit->weights[1], 0.25f);   // u along b
  EXPECT_FLOAT_EQ(hit->weights[2], 0.125f);  // v along c
  EXPECT_FALSE(intersectTriangle({{1.5f, 1.5f, 5.0f}, {0, 0, -1}}, a, b, c, 0.0f, 100.0f));
  EXPECT_FALSE(intersectTriangle(ray, a, b, c, 0.0f, 4.0f));  // beyond tMax
}

TEST(RayPrimitives, QuadWeightsFollowTheRing) {
  const glm::vec3 a(0, 0, 0), b(1, 0, 0), c(1, 1, 0), d(0, 1, 0);
  for (glm::vec2 p : {glm::vec2(0.7f, 0.2f), glm::vec2(0.2f, 0.7f)}) {
    const auto hit = intersectQuad({{p.x, p.y, 1.0f}, {0, 0, -1}}, a, b, c, d, 0.0f, 10.0f);
    ASSERT_TRUE(hit);
    const glm::vec3 q =
        hit->weights[0] * a + hit->weights[1] * b + hit->weights[2] * c + hit->weights[3] * d;
    EXPECT_NEAR(q.x, p.x, 1e-6f);
    EXPECT_NEAR(q.y, p.y, 1e-6f);
    EXPECT_NEAR(hit->weights[0] + hit->weights[1] + hit->weights[2] + hit->weights[3], 1.0f, 1e-6f);
  }
}

// Rays aimed at known points of twisted patches come back with those (u, v), t, from any side.
TEST(RayPrimitives, BilinearPatchIsExactOnTwistedPatches) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> uni(0.02f, 0.98f), off(-1.0f, 1.0f);
  const glm::vec3 p00(0, 0, 0), p10(1, 0, 0.3f), p01(0, 1, -0.4f), p11(1, 1, 0.9f);
  for (int i = 0; i < 200; ++i) {
    const float u = uni(rng), v = uni(rng);
    const glm::vec3 target = patchPoint(p00, p10, p01, p11, u, v);
    const glm::vec3 dir = glm::normalize(glm::vec3(off(rng), off(rng), -1.0f - std::abs(off(rng))));
    const Ray ray{target - 3.0f * dir, dir};
    const auto hit = intersectBilinearPatch(ray, p00, p10, p01, p11, 0.0f, 100.0f);
    ASSERT_TRUE(hit) << i;
    // A steep ray can meet the twisted patch twice; the nearer is reported.
    EXPECT_LE(hit->t, 3.0f + 1e-4f) << i;
    const glm::vec3 at = ray.origin + hit->t * ray.direction;
    EXPECT_NEAR(glm::distance(at, patchPoint(p00, p10, p01, p11, hit->u, hit->v)), 0.0f, 1e-4f);
    if (std::abs(hit->t - 3.0f) < 1e-3f) {
      EXPECT_NEAR(hit->u, u, 1e-3f) << i;
      EXPECT_NEAR(hit->v, v, 1e-3f) << i;
    }
  }
  // Outside the patch's parameter square: a miss.
  const glm::vec3 outside = patchPoint(p00, p10, p01, p11, 1.3f, 0.5f);
  EXPECT_FALSE(intersectBilinearPatch({outside + glm::vec3(0, 0, 3), {0, 0, -1}}, p00, p10, p01,
                                      p11, 0.0f, 100.0f));
}

TEST(RayPrimitives, BilinearPatchHandlesPlanarPatchesAndRaysAlongAnyAxis) {
  // A planar (affine) patch makes the quadratic linear.
  const glm::vec3 p00(0, 0, 0), p10(2, 0, 0), p01(0, 0, 2), p11(2, 0, 2);
  const auto hit =
      intersectBilinearPatch({{0.5f, 4.0f, 1.5f}, {0, -2, 0}}, p00, p10, p01, p11, 0.0f, 100.0f);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->t, 2.0f, 1e-6f);
  EXPECT_NEAR(hit->u, 0.25f, 1e-6f);
  EXPECT_NEAR(hit->v, 0.75f, 1e-6f);
  EXPECT_FALSE(intersectBilinearPatch({{0.5f, 4.0f, 1.5f}, {1, 0, 0}}, p00, p10, p01, p11, 0.0f,
                                      100.0f));  // parallel to it
}

// The pixels a ray's prism walk visits equal the pixels of densely sampled points on it.
void expectTraversalMatchesSampling(const CaptureCamera& cam, const Ray& ray, float d0, float d1) {
  const PrismWalls walls{cam};
  const TraversalGrid grid{0.0f, 0, cam.width - 1, cam.height - 1};
  std::vector<glm::ivec2> visited;
  float last = -1e30f;
  traverseCells(walls, grid, ray, 0.0f, 100.0f, d0, d1, [&](int x, int y, float t0, float t1) {
    EXPECT_LE(t0, t1);
    EXPECT_GE(t0, last - 1e-4f);  // front to back
    last = t1;
    visited.push_back({x, y});
    return true;
  });
  std::set<std::pair<int, int>> sampled;
  for (int i = 0; i <= 1000000; ++i) {
    const float t = 100.0f * float(i) / 1000000.0f;
    const glm::vec3 p = ray.origin + t * ray.direction;
    if (-p.z < d0 || -p.z > d1) continue;
    const glm::vec2 q = walls.imagePosition(p);
    if (q.x < 0 || q.y < 0 || q.x >= float(cam.width) || q.y >= float(cam.height)) continue;
    sampled.insert({int(q.x), int(q.y)});
  }
  std::set<std::pair<int, int>> walked;
  for (glm::ivec2 v : visited) walked.insert({v.x, v.y});
  EXPECT_EQ(walked.size(), visited.size()) << "a pixel visited twice";
  // Sampling can only miss corner-clipped pixels the walk sees, never the reverse.
  for (const auto& s : sampled) EXPECT_TRUE(walked.count(s)) << s.first << "," << s.second;
  EXPECT_LE(walked.size(), sampled.size() + sampled.size() / 10 + 2);
}

TEST(PixelTraversal, OrthographicWalkVisitsThePixelsOnTheRay) {
  CaptureCamera cam;
  cam.projection = Projection::Orthographic;
  cam.width = 32;
  cam.height = 24;
  cam.orthoHeight = 2.0f;
  const Ray ray{{-2.0f, 0.7f, 1.0f}, glm::normalize(glm::vec3(0.9f, -0.5f, -0.3f))};
  expectTraversalMatchesSampling(cam, ray, 0.5f, 10.0f);
}

TEST(PixelTraversal, PerspectiveWalkVisitsThePixelsOnTheRay) {
  CaptureCamera cam;
  cam.projection = Projection::Perspective;
  cam.width = 40;
  cam.height = 30;
  cam.fovYDegrees = 50.0f;
  // From beside the capture's eye, across the frustum.
  const Ray ray{{3.0f, 1.0f, -2.0f}, glm::normalize(glm::vec3(-1.0f, -0.3f, -0.8f))};
  expectTraversalMatchesSampling(cam, ray, 0.5f, 20.0f);
}

TEST(SpaceLeaping, DistanceTransformMatchesBruteForce) {
  const int nx = 9, ny = 7, nz = 5;
  std::vector<uint8_t> occ(size_t(nx * ny * nz), 0);
  std::mt19937 rng(3);
  for (int i = 0; i < 6; ++i) occ[rng() % occ.size()] = 1;
  const std::vector<uint16_t> d = chessboardDistance(occ, nx, ny, nz);
  for (int z = 0; z < nz; ++z)
    for (int y = 0; y < ny; ++y)
      for (int x = 0; x < nx; ++x) {
        int best = 0xffff;
        for (int k = 0; k < nz; ++k)
          for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i)
              if (occ[size_t((k * ny + j) * nx + i)])
                best =
                    std::min(best, std::max({std::abs(x - i), std::abs(y - j), std::abs(z - k)}));
        EXPECT_EQ(d[size_t((z * ny + y) * nx + x)], best) << x << "," << y << "," << z;
      }
}

// A leap never jumps over a marked cell: walking the ray finely from its start to where the
// leap lands meets no marked cell.
TEST(SpaceLeaping, LeapsStopBeforeMarkedCells) {
  CaptureCamera cam;
  cam.projection = Projection::Perspective;
  cam.width = 64;
  cam.height = 64;
  cam.fovYDegrees = 40.0f;
  SpaceLeapGrid grid(cam, 8, 1.0f, 9.0f, 8);
  grid.mark({40, 20}, {44, 30}, 5.0f, 5.5f);
  grid.mark({8, 50}, {9, 52}, 2.0f, 2.1f);
  grid.finish();
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> off(-1.0f, 1.0f);
  int leaps = 0;
  for (int r = 0; r < 100; ++r) {
    const Ray ray{{off(rng), off(rng), -1.0f},
                  glm::normalize(glm::vec3(0.5f * off(rng), 0.5f * off(rng), -1.0f))};
    float t = 0.05f;
    for (int step = 0; step < 64; ++step) {
      const glm::vec3 p = ray.origin + t * ray.direction;
      if (-p.z > 9.0f) break;
      const glm::ivec3 cell = grid.cellOf(p);
      float next = grid.leap(ray, t, cell, 100.0f);
      if (next == t)
        next = grid.cellExit(ray, t, cell, 100.0f);  // marked: walk it
      else {
        ++leaps;
        for (int i = 1; i < 100; ++i) {
          const glm::vec3 q = ray.origin + (t + (next - t) * float(i) / 100.0f) * ray.direction;
          const glm::ivec3 c = grid.cellOf(q);
          EXPECT_FALSE(grid.marked(c.x, c.y, c.z)) << "ray " << r;
        }
      }
      ASSERT_GT(next, t);
      t = next + 1e-4f;
    }
  }
  EXPECT_GT(leaps, 100);
}

// The orthographic walk in cell units (GridRay) finds the cells the eye-space lookups find and
// never leaps over a marked cell either.
TEST(SpaceLeaping, OrthographicLeapsInCellUnitsStopBeforeMarkedCells) {
  CaptureCamera cam;
  cam.projection = Projection::Orthographic;
  cam.width = 64;
  cam.height = 48;
  cam.orthoHeight = 3.0f;
  SpaceLeapGrid grid(cam, 8, 1.0f, 9.0f, 8);
  ASSERT_TRUE(grid.affine());
  grid.mark({40, 20}, {44, 30}, 5.0f, 5.5f);
  grid.mark({8, 40}, {9, 42}, 2.0f, 2.1f);
  grid.finish();
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> off(-1.0f, 1.0f);
  int leaps = 0;
  for (int r = 0; r < 100; ++r) {
    const Ray ray{{1.5f * off(rng), off(rng), -1.0f},
                  glm::normalize(glm::vec3(0.4f * off(rng), 0.4f * off(rng), -1.0f))};
    const SpaceLeapGrid::GridRay g = grid.gridRay(ray);
    float t = 0.05f;
    for (int step = 0; step < 64; ++step) {
      const glm::vec3 p = ray.origin + t * ray.direction;
      if (-p.z > 9.0f) break;
      const glm::ivec3 cell = grid.cellAt(g, t);
      EXPECT_EQ(cell, grid.cellOf(p)) << "ray " << r;
      float next = grid.leap(g, t, cell, 100.0f);
      if (next == t) {
        next = grid.cellExit(g, t, cell, 100.0f);  // marked: walk it
      } else {
        ++leaps;
        for (int i = 1; i < 100; ++i) {
          const glm::vec3 q = ray.origin + (t + (next - t) * float(i) / 100.0f) * ray.direction;
          const glm::ivec3 c = grid.cellOf(q);
          EXPECT_FALSE(grid.marked(c.x, c.y, c.z)) << "ray " << r;
        }
      }
      ASSERT_GT(next, t);
      t = next + 1e-4f;
    }
  }
  EXPECT_GT(leaps, 100);
}

}  // namespace
}  // namespace deepimage::sampling
