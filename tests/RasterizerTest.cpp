// Coverage rules: shared edges cover every pixel exactly once, pixel centres at +0.5,
// the top-left fill rule, and culling only when asked.
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <span>

#include "TestScenes.h"
#include "deepimage/DataPaths.h"
#include "deepimage/Error.h"
#include "deepimage/ReferenceResolve.h"
#include "deepimage/SceneLibrary.h"
#include "raster/CoveredRows.h"
#include "raster/RowSpans.h"

namespace deepimage::test {
namespace {

constexpr int kW = 96;
constexpr int kH = 80;
constexpr float kSnapMargin = 1.0f / 64.0f;

// Signed distance in pixels from point p to the line through a and b (positive to the left).
float sideOf(glm::vec2 a, glm::vec2 b, glm::vec2 p) {
  const glm::vec2 d = b - a;
  return (d.x * (p.y - a.y) - d.y * (p.x - a.x)) / glm::length(d);
}

TEST(Rasterizer, FanCoversEachInteriorPixelExactlyOnce) {
  TestRandom rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const int sides = 3 + int(rng.next() % 30);
    const glm::vec2 centre(rng.uniform(30.0f, 66.0f), rng.uniform(30.0f, 50.0f));
    // Trial 0 puts the centre and the first vertex exactly on pixel centres: ties on edges.
    const glm::vec2 c = trial == 0 ? glm::vec2(48.5f, 40.5f) : centre;
    const float radius = rng.uniform(8.0f, 29.0f);
    std::vector<glm::vec3> pos{glm::vec3(c, 0.0f)};
    std::vector<glm::vec2> ring;
    for (int i = 0; i < sides; ++i) {
      const float a =
          2.0f * std::numbers::pi_v<float> * float(i) / float(sides) + 0.1f * float(trial);
      glm::vec2 v = c + radius * glm::vec2(std::cos(a), std::sin(a));
      if (trial == 0) v = glm::floor(v) + 0.5f;
      ring.push_back(v);
      pos.push_back(glm::vec3(v, 0.0f));
    }
    std::vector<uint32_t> idx;
    for (int i = 0; i < sides; ++i)
      idx.insert(idx.end(), {0u, uint32_t(1 + i), uint32_t(1 + (i + 1) % sides)});
    const DeepImage deep = captureAll(triangleScene(pos, idx), pixelView(kW, kH), kW, kH);
    for (int y = 0; y < kH; ++y) {
      for (int x = 0; x < kW; ++x) {
        const glm::vec2 p(float(x) + 0.5f, float(kH - 1 - y) + 0.5f);  // world y is up
        float inside = 1e9f;  // distance to the polygon boundary, negative outside
        for (int i = 0; i < sides; ++i) {
          const float s = sideOf(ring[size_t(i)], ring[size_t((i + 1) % sides)], p);
          inside = std::min(inside, s);
        }
        const uint32_t n = deep.count(size_t(y) * kW + size_t(x));
        ASSERT_LE(n, 1u) << "double coverage at " << x << "," << y << " trial " << trial;
        // Vertices snap to a sub-pixel grid, so only centres clear of a margin are decided.
        if (inside > kSnapMargin) {
          ASSERT_EQ(n, 1u) << "gap at " << x << "," << y << " trial " << trial;
        }
        if (inside < -kSnapMargin) {
          ASSERT_EQ(n, 0u) << "outside at " << x << "," << y;
        }
      }
    }
  }
}

// A jittered grid of triangles larger than the viewport, diagonals alternating: every pixel
// of the image must receive exactly one fragment.
Scene jitteredGrid(int cells, float lo, float hi, uint64_t seed) {
  TestRandom rng(seed);
  std::vector<glm::vec3> pos;
  const float step = (hi - lo) / float(cells);
  for (int j = 0; j <= cells; ++j)
    for (int i = 0; i <= cells; ++i) {
      glm::vec2 p(lo + step * float(i), lo + step * float(j));
      if (i > 0 && i < cells && j > 0 && j < cells)
        p += glm::vec2(rng.uniform(-0.2f, 0.2f), rng.uniform(-0.2f, 0.2f)) * step;
      // Some vertices snap to pixel centres and pixel corners to force edge ties.
      if ((i + j) % 7 == 0) p = glm::floor(p) + 0.5f;
      if ((i + j) % 11 == 0) p = glm::floor(p);
      pos.push_back(glm::vec3(p, 0.0f));
    }
  std::vector<uint32_t> idx;
  for (int j = 0; j < cells; ++j)
    for (int i = 0; i < cells; ++i) {
      const uint32_t a = uint32_t(j * (cells + 1) + i), b = a + 1;
      const uint32_t c = a + uint32_t(cells + 1), d = c + 1;
      if ((i + j) % 2)
        idx.insert(idx.end(), {a, b, d, a, d, c});
      else
        idx.insert(idx.end(), {a, b, c, b, d, c});
    }
  return triangleScene(pos, idx);
}

TEST(Rasterizer, TessellatedGridCoversEveryPixelExactlyOnce) {
  for (uint64_t seed = 1; seed <= 4; ++seed) {
    // Cells of 5 pixels or more, so jitter plus snapping never folds a triangle over.
    const Scene grid = jitteredGrid(int(6 + 4 * seed), -13.0f, 113.0f, seed);
    const DeepImage deep = captureAll(grid, pixelView(kW, kH), kW, kH);
    for (size_t p = 0; p < deep.pixelCount(); ++p)
      ASSERT_EQ(deep.count(p), 1u) << "pixel " << p % kW << "," << p / kW << " seed " << seed;
  }
}

TEST(Rasterizer, TessellatedGridInPerspectiveCoversEveryPixelExactlyOnce) {
  Scene grid = jitteredGrid(40, -200.0f, 200.0f, 9);
  View v;
  v.camera.eye = glm::vec3(3.0f, 2.0f, 60.0f);
  v.camera.target = glm::vec3(0.0f, 0.0f, 0.0f);
  v.camera.fovYDegrees = 50.0f;
  v.camera.nearPlane = 1.0f;
  v.camera.farPlane = 1000.0f;
  const DeepImage deep = captureAll(grid, v, kW, kH);
  for (size_t p = 0; p < deep.pixelCount(); ++p) ASSERT_EQ(deep.count(p), 1u) << p;
}

TEST(Rasterizer, PixelCentresAndTopLeftRule) {
  // An axis-aligned rectangle whose edges pass exactly through pixel centres: left and top
  // edges include those pixels, right and bottom edges exclude them.
  const float x0 = 10.5f, x1 = 20.5f, yb = 5.5f, yt = 15.5f;  // world y up
  Scene s = triangleScene({{x0, yb, 0}, {x1, yb, 0}, {x1, yt, 0}, {x0, yt, 0}}, {0, 1, 2, 0, 2, 3});
  const DeepImage deep = captureAll(s, pixelView(kW, kH), kW, kH);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const float cx = float(x) + 0.5f;
      const float cy = float(kH - 1 - y) + 0.5f;
      // Window y points down, so the world's top edge (yt) is the raster's top edge.
      const bool expected = cx >= x0 && cx < x1 && cy <= yt && cy > yb;
      ASSERT_EQ(deep.count(size_t(y) * kW + size_t(x)), expected ? 1u : 0u) << x << "," << y;
    }
}

TEST(Rasterizer, CullsOnlyWhenAsked) {
  // Counter-clockwise in world xy (y up) faces the camera looking down -z: a GL front face.
  Scene ccw = triangleScene({{10, 10, 0}, {50, 10, 0}, {10, 50, 0}}, {0, 1, 2});
  Scene cw = triangleScene({{10, 10, 0}, {10, 50, 0}, {50, 10, 0}}, {0, 1, 2});
  const View v = pixelView(kW, kH);
  EXPECT_GT(captureAll(ccw, v, kW, kH).fragmentCount(), 0u);
  EXPECT_GT(captureAll(cw, v, kW, kH).fragmentCount(), 0u);
  EXPECT_GT(captureAll(ccw, v, kW, kH, 0, Shading::Unlit, CullMode::Back).fragmentCount(), 0u);
  EXPECT_EQ(captureAll(cw, v, kW, kH, 0, Shading::Unlit, CullMode::Back).fragmentCount(), 0u);
  EXPECT_EQ(captureAll(ccw, v, kW, kH, 0, Shading::Unlit, CullMode::Front).fragmentCount(), 0u);
  EXPECT_GT(captureAll(cw, v, kW, kH, 0, Shading::Unlit, CullMode::Front).fragmentCount(), 0u);
}

TEST(Rasterizer, DegenerateAndOffscreenTrianglesProduceNothing) {
  Scene s = triangleScene({{10, 10, 0},
                           {20, 20, 0},
                           {30, 30, 0},  // zero area
                           {-50, -50, 0},
                           {-10, -50, 0},
                           {-50, -10, 0},  // off screen
                           {10, 10, 0},
                           {10, 10, 0},
                           {40, 12, 0}},  // repeated vertex
                          {0, 1, 2, 3, 4, 5, 6, 7, 8});
  EXPECT_EQ(captureAll(s, pixelView(kW, kH), kW, kH).fragmentCount(), 0u);
}

TEST(Rasterizer, RejectsBadSizes) {
  Scene s = triangleScene({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {0, 1, 2});
  EXPECT_THROW(captureAll(s, pixelView(4, 4), 0, 4), Error);
  EXPECT_THROW(captureAll(s, pixelView(4, 4), 4, 20000), Error);
}

}  // namespace
}  // namespace deepimage::test

namespace deepimage::test {
namespace {

// A triangle's edge set-up over a tile, as the rasterizer makes it.
struct TileEdges {
  int64_t e[3], stepX[3], stepY[3];
  uint8_t bias[3];
  int columns, rows;

  TileEdges() = default;
  // A random triangle over a tile of random size: from sub-pixel slivers to ones reaching
  // far into the guard band.
  TileEdges(TestRandom& rng, int trial) {
    constexpr int64_t kSub = int64_t(1) << 14;
    const int64_t reach = trial % 4 == 0 ? (int64_t(1) << 28) : (int64_t(1) << (10 + trial % 12));
    int32_t x[3], y[3];
    // Every third trial puts the vertices on a coarse grid (whole pixels, half pixels): edges
    // through pixel centres and divisions without remainder, where off-by-one errors hide.
    const int64_t grid = trial % 3 == 0 ? kSub / int64_t(1 + rng.next() % 2) : 1;
    for (int i = 0; i < 3; ++i) {
      x[i] = int32_t((int64_t(rng.next() % uint64_t(2 * reach)) - reach) / grid * grid + 32 * kSub);
      y[i] = int32_t((int64_t(rng.next() % uint64_t(2 * reach)) - reach) / grid * grid + 32 * kSub);
    }
    columns = 1 + int(rng.next() % 64);
    rows = 1 + int(rng.next() % 64);
    const int64_t px = kSub / 2, py = kSub / 2;  // the centre of the tile's pixel (0, 0)
    for (int i = 0; i < 3; ++i) {
      const int a = (i + 1) % 3, b = (i + 2) % 3;
      e[i] = raster::edgeAt(x[a], y[a], x[b], y[b], px, py);
      stepX[i] = -int64_t(y[b] - y[a]) * kSub;
      stepY[i] = int64_t(x[b] - x[a]) * kSub;
      bias[i] = uint8_t(rng.next() % 2);
    }
  }

  bool inside(int kx, int ky) const {
    for (int i = 0; i < 3; ++i)
      if (e[i] + ky * stepY[i] + kx * stepX[i] - bias[i] < 0) return false;
    return true;
  }
};

// RowSpans.h's row range against testing every pixel: no covered pixel lies outside it.
TEST(RowSpans, RowRangeHoldsEveryCoveredPixel) {
  TestRandom rng(11);
  int narrowed = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const TileEdges t(rng, trial);
    int64_t firstRow, lastRow;
    raster::rowRange(t.e, t.stepX, t.stepY, t.bias, t.columns - 1, t.rows - 1, firstRow, lastRow);
    narrowed += firstRow > 0 || lastRow < t.rows - 1;
    for (int ky = 0; ky < t.rows; ++ky) {
      for (int kx = 0; kx < t.columns; ++kx) {
        const bool inRange = ky >= firstRow && ky <= lastRow;
        ASSERT_TRUE(inRange || !t.inside(kx, ky))
            << "trial " << trial << " pixel " << kx << "," << ky;
      }
    }
  }
  EXPECT_GT(narrowed, 1000);  // and it does leave rows out
}

// The rows coveredRows() finds, against testing every pixel.
void expectCoveredRows(const TileEdges& t, const char* target, int trial) {
  raster::CoveredRow covered[64 + raster::kCoveredRowsSlack];
  const int n = raster::coveredRows(t.e, t.stepX, t.stepY, t.bias, t.columns - 1, t.rows, covered);
  int k = 0;
  for (int ky = 0; ky < t.rows; ++ky) {
    int first = t.columns, last = -1;
    for (int kx = 0; kx < t.columns; ++kx)
      if (t.inside(kx, ky)) first = std::min(first, kx), last = kx;
    if (last < 0) continue;
    ASSERT_LT(k, n) << target << " trial " << trial << " row " << ky;
    EXPECT_EQ(raster::coveredRowIndex(covered[k]), ky) << target << " trial " << trial;
    ASSERT_EQ(raster::coveredRowFirst(covered[k]), first) << target << " trial " << trial;
    ASSERT_EQ(raster::coveredRowLast(covered[k]), last) << target << " trial " << trial;
    ++k;
  }
  ASSERT_EQ(k, n) << target << " trial " << trial;
}

// CoveredRows.h against testing every pixel, on every SIMD target this build has and this
// CPU runs (the vector width changes how rows fall into vectors, and the compress step is a
// different instruction on each).
TEST(CoveredRows, EqualTestingEveryPixelOnEveryTarget) {
  const std::vector<int64_t> targets = hwy::SupportedAndGeneratedTargets();
  ASSERT_FALSE(targets.empty());
  for (int64_t target : targets) {
    hwy::SetSupportedTargetsForTest(target);
    TestRandom rng(12);
    for (int trial = 0; trial < 4000; ++trial) {
      ASSERT_NO_FATAL_FAILURE(
          expectCoveredRows(TileEdges(rng, trial), hwy::TargetName(target), trial));
    }
    // An edge crossing the row exactly at a pixel centre, at every column and for many steps:
    // for some (step 75 or 49 pixels' worth of sub-pixels, among others) the estimate in
    // double precision rounds to the next column, and only the exact test puts it back.
    for (int pixels = 1; pixels < 400; ++pixels)
      for (int column = 0; column < 64; ++column)
        for (int side = 0; side < 2; ++side) {
          TileEdges t;
          t.columns = 64;
          t.rows = 3;
          const int64_t step = int64_t(pixels) << 14;
          for (int i = 0; i < 3; ++i)
            t.e[i] = int64_t(1) << 40, t.stepX[i] = t.stepY[i] = 0, t.bias[i] = 0;
          // side 0: inside from the column on (a left edge); side 1: up to it (a right one).
          t.stepX[0] = side == 0 ? step : -step;
          t.bias[0] = uint8_t(column % 2);
          t.e[0] = (side == 0 ? -step * column : step * column) + t.bias[0];
          ASSERT_NO_FATAL_FAILURE(expectCoveredRows(t, hwy::TargetName(target), pixels));
        }
  }
  hwy::SetSupportedTargetsForTest(0);  // back to what the CPU supports
}

// A sink that asks for four passes, counting and shading in turn, and keeps what each
// delivers per pixel, in the order it arrived.
class FourPassSink final : public CaptureSink {
 public:
  int passCount() const override { return 4; }
  bool passCountsOnly(int pass) const override { return pass % 2 == 0; }
  void beginPass(int pass, int width, int height) override {
    mPixels[pass].assign(size_t(width) * size_t(height), {});
  }
  // A pixel's fragments come from one thread per pass (CaptureSink.h): no lock needed.
  void capture(int pass, std::span<const PixelFragment> batch) override {
    for (const PixelFragment& pf : batch) mPixels[pass][pf.pixel].push_back(pf.fragment);
  }
  void countRuns(int pass, std::span<const PixelRun> runs) override {
    for (const PixelRun& run : runs)
      for (uint32_t i = 0; i < run.length; ++i) mPixels[pass][run.first + i].push_back({});
  }
  std::vector<std::vector<Fragment>> mPixels[4];
};

// Every pass of the four delivered, pixel by pixel, what one pass finds: the counting passes as
// many fragments, the shading passes the same ones in the same order.
void expectFourPassesDeliver(const FourPassSink& sink, const RasterStats& stats,
                             const DeepImage& expected) {
  ASSERT_EQ(stats.fragmentsPerPass.size(), 4u);
  for (uint64_t n : stats.fragmentsPerPass) EXPECT_EQ(n, expected.fragmentCount());
  for (size_t p = 0; p < sink.mPixels[0].size(); ++p) {
    const std::span<const Fragment> want = expected.pixel(p);
    for (int pass : {0, 2}) ASSERT_EQ(sink.mPixels[pass][p].size(), want.size()) << "pixel " << p;
    for (int pass : {1, 3})
      ASSERT_TRUE(std::ranges::equal(sink.mPixels[pass][p], want))
          << "pass " << pass << " pixel " << p;
  }
}

// The passes after the first shade the coverage the first one kept (Rasterizer.cpp): every
// later pass must deliver what a single pass finds, pixel by pixel and in the same order.
TEST(Rasterizer, LaterPassesDeliverWhatOnePassFinds) {
  for (const char* name : {"hairball", "planes", "tori"}) {
    const Scene scene = makeLibraryScene(name, DataPaths::fromEnvironment());  // built in code
    RasterOptions raster;
    raster.width = 150;  // not a whole number of 64-pixel tiles
    raster.height = 100;
    for (const View& view : scene.views) {
      SCOPED_TRACE(std::string(name) + " " + view.name);
      DeepImageCapture single;
      rasterize(scene, view, raster, single);
      const DeepImage expected = single.finish();
      ASSERT_GT(expected.fragmentCount(), 0u);
      FourPassSink sink;
      expectFourPassesDeliver(sink, rasterize(scene, view, raster, sink), expected);
    }
  }
}

// A workspace carries last frame's buffers (RasterOptions::workspace), never its contents:
// frames that share one, between other scenes and sizes (fewer and more tiles, fewer and more
// triangles), deliver what fresh buffers deliver, in one pass and in four.
TEST(Rasterizer, KeptWorkspaceChangesNoFragment) {
  const DataPaths data = DataPaths::fromEnvironment();
  const Scene hairball = makeLibraryScene("hairball", data);  // built in code
  const Scene planes = makeLibraryScene("planes", data);
  struct Frame {
    const Scene* scene;
    int width, height;
  };
  const Frame frames[] = {{&hairball, 150, 100}, {&planes, 70, 40},   {&hairball, 150, 100},
                          {&planes, 200, 130},   {&hairball, 33, 21}, {&hairball, 150, 100}};
  RasterOptions kept;
  kept.workspace = makeRasterWorkspace();
  for (const Frame& f : frames) {
    SCOPED_TRACE(f.scene->name + " " + std::to_string(f.width) + "x" + std::to_string(f.height));
    RasterOptions fresh;
    fresh.width = kept.width = f.width;
    fresh.height = kept.height = f.height;
    const View& view = f.scene->views.front();
    DeepImageCapture want, got;
    rasterize(*f.scene, view, fresh, want);
    rasterize(*f.scene, view, kept, got);
    const DeepImage expected = want.finish(), actual = got.finish();
    ASSERT_GT(expected.fragmentCount(), 0u);
    EXPECT_TRUE(actual.offsets() == expected.offsets());
    EXPECT_TRUE(actual.fragments() == expected.fragments());
    FourPassSink sink;
    expectFourPassesDeliver(sink, rasterize(*f.scene, view, kept, sink), expected);
  }
}

}  // namespace
}  // namespace deepimage::test
