#include "deepimage/Rasterizer.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <memory>
#include <type_traits>

#include "deepimage/Error.h"
#include "raster/FragmentShader.h"
#include "raster/RowSpans.h"
#include "raster/SpanShader.h"
#include "raster/TriangleSetup.h"

namespace deepimage {
namespace {

using raster::Geometry;
using raster::kSubPixel;
using raster::kTileSize;
using raster::SetupTriangle;

constexpr size_t kBatchSize = 1024;

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
      .count();
}

// Collects a tile's fragments, or its runs of covered pixels in a counting pass, and hands
// them to the sink in batches.
template <class T>
class Batch {
 public:
  Batch(CaptureSink& sink, int pass) : mSink(sink), mPass(pass) {}
  ~Batch() { flush(); }
  void push(const T& item) {
    mData[mSize++] = item;
    if (mSize == kBatchSize) flush();
  }
  void flush() {
    if (!mSize) return;
    if constexpr (std::is_same_v<T, PixelRun>)
      mSink.countRuns(mPass, std::span<const PixelRun>(mData.data(), mSize));
    else
      mSink.capture(mPass, std::span<const PixelFragment>(mData.data(), mSize));
    mSize = 0;
  }

 private:
  CaptureSink& mSink;
  int mPass;
  size_t mSize = 0;
  std::array<T, kBatchSize> mData;
};

// The triangle's constants for the SIMD span shader (SpanShader.h).
void setUpSpan(const SetupTriangle& t, raster::SpanTriangle& st) {
  for (int i = 0; i < 3; ++i) {
    st.invW[i] = t.invW[i];
    st.depthW[i] = t.eyeDepth[i] * t.invW[i];
    st.u[i] = t.uv[i].x;
    st.v[i] = t.uv[i].y;
    st.uW[i] = t.uv[i].x * t.invW[i];
    st.vW[i] = t.uv[i].y * t.invW[i];
    st.nx[i] = t.normal[i].x;
    st.ny[i] = t.normal[i].y;
    st.nz[i] = t.normal[i].z;
  }
}

// The span shader's buffers, one set per tile: set up once, not once per triangle (zeroing
// the input per triangle measured 4% of the capture).
struct ShadeScratch {
  raster::SpanInput in;
  raster::SpanResult out;
  uint32_t pixels[raster::SpanInput::kCapacity];
};

// Returns the number of fragments: pixels covered within [x0, x1] x [y0, y1].
template <bool kShade, class Out>
uint64_t rasterizeTriangle(const SetupTriangle& t, const raster::FragmentShader& shader, int x0,
                           int y0, int x1, int y1, int width, bool simdShading,
                           ShadeScratch& scratch, Out& out) {
  int64_t e[3], stepX[3], stepY[3];
  const int64_t px = int64_t(x0) * kSubPixel + kSubPixel / 2;
  const int64_t py = int64_t(y0) * kSubPixel + kSubPixel / 2;
  for (int i = 0; i < 3; ++i) {
    const int a = (i + 1) % 3, b = (i + 2) % 3;
    e[i] = raster::edgeAt(t.x[a], t.y[a], t.x[b], t.y[b], px, py);
    stepX[i] = -int64_t(t.y[b] - t.y[a]) * kSubPixel;
    stepY[i] = int64_t(t.x[b] - t.x[a]) * kSubPixel;
  }
  const raster::ShadeMaterial& material = shader.material(t.material);
  const bool textured = material.texture != nullptr;
  const glm::vec3 uvw0(t.uv[0].x * t.invW[0], t.uv[1].x * t.invW[1], t.uv[2].x * t.invW[2]);
  const glm::vec3 vvw0(t.uv[0].y * t.invW[0], t.uv[1].y * t.invW[1], t.uv[2].y * t.invW[2]);
  const glm::vec3 invW(t.invW[0], t.invW[1], t.invW[2]);
  const glm::vec3 depthW(t.eyeDepth[0] * t.invW[0], t.eyeDepth[1] * t.invW[1],
                         t.eyeDepth[2] * t.invW[2]);

  // Perspective-correct uv at edge values (e0, e1, e2): barycentrics scaled by 1/w.
  auto uvAt = [&](const glm::vec3& b) {
    const float s = 1.0f / glm::dot(b, invW);
    return glm::vec2(glm::dot(b, uvw0), glm::dot(b, vvw0)) * s;
  };

  // Inlined on purpose: called per fragment, and GCC otherwise leaves the call in the loop.
  [[maybe_unused]] auto shadeAt = [&](int64_t r0, int64_t r1, int64_t r2)
      __attribute__((always_inline)) {
    const glm::vec3 b{float(r0), float(r1), float(r2)};
    const float perspective = glm::dot(b, invW);
    const float depth = glm::dot(b, depthW) / perspective;
    const float s = 1.0f / perspective;
    const glm::vec3 l = b * invW * s;  // perspective-correct barycentrics
    const glm::vec2 uv = l.x * t.uv[0] + l.y * t.uv[1] + l.z * t.uv[2];
    const glm::vec3 n = l.x * t.normal[0] + l.y * t.normal[1] + l.z * t.normal[2];
    glm::vec2 dx(0.0f), dy(0.0f);
    if (textured) {
      const glm::vec3 bx(float(r0 + stepX[0]), float(r1 + stepX[1]), float(r2 + stepX[2]));
      const glm::vec3 by(float(r0 + stepY[0]), float(r1 + stepY[1]), float(r2 + stepY[2]));
      dx = uvAt(bx) - uv;
      dy = uvAt(by) - uv;
    }
    return Fragment{shader.shade(material, uv, dx, dy, n), depth};
  };

  // The SIMD path's inputs (SpanShader.h): the triangle's, set up here; the material's, by
  // the shader; the buffers, per tile.
  [[maybe_unused]] raster::SpanTriangle spanTriangle;
  const raster::SpanShading& spanShading = material.span;
  raster::SpanInput& spanIn = scratch.in;
  raster::SpanResult& spanOut = scratch.out;
  uint32_t* spanPixels = scratch.pixels;
  // Shades the fragments gathered so far and hands them on.
  // (Generic, so that the counting pass, which pushes runs, never instantiates it.)
  [[maybe_unused]] auto flushSpan = [&](auto& to) {
    if (!spanIn.n) return;
    raster::shadeSpan(spanTriangle, spanShading, spanIn, spanOut);
    for (int k = 0; k < spanIn.n; ++k)
      to.push(PixelFragment{spanPixels[k], Fragment{spanOut.rgba[k], spanOut.depth[k]}});
    spanIn.n = 0;
  };
  if constexpr (kShade) setUpSpan(t, spanTriangle);
  [[maybe_unused]] const bool simd = kShade && simdShading && material.spanReady;
  uint64_t fragments = 0;
  // Only the rows where the triangle meets the columns x0..x1 (a long thin triangle crossing
  // a tile touches a few of its rows): 78% of the rows visited in the power plant were empty.
  int64_t firstRow, lastRow;
  raster::rowRange(e, stepX, stepY, t.edgeBias, x1 - x0, y1 - y0, firstRow, lastRow);
  for (int i = 0; i < 3; ++i) e[i] += firstRow * stepY[i];
  for (int y = y0 + int(firstRow); y <= y0 + int(lastRow); ++y) {
    int64_t first, last;
    raster::rowSpan(e, stepX, t.edgeBias, x0, x1, first, last);
    if (first <= last) {
      const uint32_t row = uint32_t(y) * uint32_t(width);
      fragments += uint64_t(last - first + 1);
      if constexpr (!kShade) {
        out.push(PixelRun{row + uint32_t(x0 + first), uint32_t(last - first + 1)});
      } else {
        const int n = int(last - first + 1);
        int64_t r0 = e[0] + first * stepX[0], r1 = e[1] + first * stepX[1],
                r2 = e[2] + first * stepX[2];
        const uint32_t pixel = row + uint32_t(x0 + first);
        if (simd) {
          for (int k = 0; k < n; ++k) {
            if (spanIn.n == raster::kMaxSpan) flushSpan(out);
            const int q = spanIn.n++;
            spanPixels[q] = pixel + uint32_t(k);
            // The scalar path's roundings of the exact edge values (see shadeAt).
            const int64_t r[3] = {r0, r1, r2};
            for (int i = 0; i < 3; ++i) {
              spanIn.edge[i][q] = float(r[i]);
              if (spanShading.textured) {
                spanIn.right[i][q] = float(r[i] + stepX[i]);
                spanIn.down[i][q] = float(r[i] + stepY[i]);
              }
            }
            r0 += stepX[0], r1 += stepX[1], r2 += stepX[2];
          }
        } else {
          for (int k = 0; k < n; ++k) {
            out.push(PixelFragment{pixel + uint32_t(k), shadeAt(r0, r1, r2)});
            r0 += stepX[0], r1 += stepX[1], r2 += stepX[2];
          }
        }
      }
    }
    e[0] += stepY[0], e[1] += stepY[1], e[2] += stepY[2];
  }
  if constexpr (kShade) flushSpan(out);
  return fragments;
}

uint64_t runPass(const Geometry& g, const raster::FragmentShader& shader, CaptureSink& sink,
                 int pass, const RasterOptions& options) {
  const bool countsOnly = sink.passCountsOnly(pass);
  const size_t tiles = g.bins.size();
  std::atomic<uint64_t> fragments{0};
  std::atomic<size_t> done{0};
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, tiles, 1),
      [&](const tbb::blocked_range<size_t>& range) {
        for (size_t tile = range.begin(); tile != range.end(); ++tile) {
          Batch<PixelFragment> fragmentBatch(sink, pass);
          Batch<PixelRun> runBatch(sink, pass);
          const auto scratch = std::make_unique<ShadeScratch>();
          uint64_t tileFragments = 0;
          const int tx0 = int(tile % size_t(g.tilesX)) * kTileSize;
          const int ty0 = int(tile / size_t(g.tilesX)) * kTileSize;
          const int tx1 = std::min(tx0 + kTileSize, g.width) - 1;
          const int ty1 = std::min(ty0 + kTileSize, g.height) - 1;
          for (const SetupTriangle* triangle : g.bins[tile]) {
            const SetupTriangle& t = *triangle;
            const int x0 = std::max(t.minX, tx0), x1 = std::min(t.maxX, tx1);
            const int y0 = std::max(t.minY, ty0), y1 = std::min(t.maxY, ty1);
            tileFragments +=
                countsOnly ? rasterizeTriangle<false>(t, shader, x0, y0, x1, y1, g.width, false,
                                                      *scratch, runBatch)
                           : rasterizeTriangle<true>(t, shader, x0, y0, x1, y1, g.width,
                                                     options.simdShading, *scratch, fragmentBatch);
          }
          fragmentBatch.flush();
          runBatch.flush();
          fragments += tileFragments;
          const size_t finished = ++done;
          if (options.progress) options.progress(double(finished) / double(tiles));
        }
      },
      tbb::simple_partitioner());
  return fragments.load();
}

}  // namespace

RasterStats rasterize(const Scene& scene, const View& view, const RasterOptions& options,
                      CaptureSink& sink) {
  if (options.width <= 0 || options.height <= 0 || options.width > 16384 || options.height > 16384)
    throw Error("image size " + std::to_string(options.width) + "x" +
                std::to_string(options.height) + " is out of range (1 to 16384 per side)");
  if (options.threads < 0) throw Error("thread count must be positive");
  const int threads =
      options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  RasterStats stats;
  arena.execute([&] {
    auto start = std::chrono::steady_clock::now();
    const Geometry g =
        raster::setupGeometry(scene, view, options.width, options.height, options.cull);
    stats.stages.push_back({"geometry", msSince(start)});
    stats.trianglesSubmitted = g.stats.submitted;
    stats.trianglesRejected = g.stats.rejected;
    stats.trianglesClipped = g.stats.clipped;
    stats.trianglesRasterized = g.triangleCount;

    const raster::FragmentShader shader(scene, options.shading);
    const int passes = sink.passCount();
    for (int pass = 0; pass < passes; ++pass) {
      // The sink's own work between passes (a prefix sum, an allocation) is the sink's to time.
      sink.beginPass(pass, options.width, options.height);
      start = std::chrono::steady_clock::now();
      stats.fragmentsPerPass.push_back(runPass(g, shader, sink, pass, options));
      stats.stages.push_back(
          {passes == 1 ? "raster" : "raster pass " + std::to_string(pass + 1), msSince(start)});
      sink.endPass(pass);
    }
  });
  return stats;
}

const char* toString(Shading shading) {
  switch (shading) {
    case Shading::Lit: return "lit";
    case Shading::Unlit: return "unlit";
    case Shading::Uv: return "uv";
    case Shading::Normal: return "normal";
  }
  return "?";
}

const char* toString(CullMode cull) {
  switch (cull) {
    case CullMode::None: return "none";
    case CullMode::Back: return "back";
    case CullMode::Front: return "front";
  }
  return "?";
}

}  // namespace deepimage
