#include "deepimage/Rasterizer.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <memory>
#include <type_traits>
#if defined(__x86_64__)
#include <x86intrin.h>
#endif

#include "deepimage/Error.h"
#include "deepimage/Octahedral.h"
#include "raster/CoveredRows.h"
#include "raster/FragmentShader.h"
#include "raster/RowSpans.h"
#include "raster/SpanShader.h"
#include "raster/TriangleSetup.h"
#include "util/Timing.h"

namespace deepimage {
namespace {

using raster::Geometry;
using raster::kSubPixel;
using raster::kTileSize;
using raster::SetupTriangle;

constexpr size_t kBatchSize = 1024;

using util::msSince;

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

// A geometry capture's batch (CaptureSink::captureGeometry): fragments with their eye-space
// normals beside them, in a second array.
class GeometryBatch {
 public:
  GeometryBatch(CaptureSink& sink, int pass) : mSink(sink), mPass(pass) {}
  ~GeometryBatch() { flush(); }
  void push(const PixelFragment& item, uint32_t normal) {
    mData[mSize] = item;
    mNormals[mSize++] = normal;
    if (mSize == kBatchSize) flush();
  }
  void flush() {
    if (!mSize) return;
    mSink.captureGeometry(mPass, std::span<const PixelFragment>(mData.data(), mSize),
                          std::span<const uint32_t>(mNormals.data(), mSize));
    mSize = 0;
  }

 private:
  CaptureSink& mSink;
  int mPass;
  size_t mSize = 0;
  std::array<PixelFragment, kBatchSize> mData;
  std::array<uint32_t, kBatchSize> mNormals;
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
  bool timed = false;  // RasterOptions::timeShading: ticks (shadeTicks) and fragments shaded
  uint64_t ticks = 0, fragments = 0;
};

// A cheap clock for timing each span shader call: the cycle counter where there is one
// (converted to time against steady_clock over the whole render), else nanoseconds.
uint64_t shadeTicks() {
#if defined(__x86_64__)
  return __rdtsc();
#else
  return uint64_t(std::chrono::duration_cast<std::chrono::nanoseconds>(
                      std::chrono::steady_clock::now().time_since_epoch())
                      .count());
#endif
}

// The triangle's three edge functions at the centre of pixel (x, y), exact.
void edgeValues(const SetupTriangle& t, int x, int y, int64_t e[3]) {
  const int64_t px = int64_t(x) * kSubPixel + kSubPixel / 2;
  const int64_t py = int64_t(y) * kSubPixel + kSubPixel / 2;
  for (int i = 0; i < 3; ++i) {
    const int a = (i + 1) % 3, b = (i + 2) % 3;
    e[i] = raster::edgeAt(t.x[a], t.y[a], t.x[b], t.y[b], px, py);
  }
}

// How the edge functions change from one pixel to the next, right and down.
void edgeSteps(const SetupTriangle& t, int64_t stepX[3], int64_t stepY[3]) {
  for (int i = 0; i < 3; ++i) {
    const int a = (i + 1) % 3, b = (i + 2) % 3;
    stepX[i] = -int64_t(t.y[b] - t.y[a]) * kSubPixel;
    stepY[i] = int64_t(t.x[b] - t.x[a]) * kSubPixel;
  }
}

// The rows of [y0, y1] where the triangle covers pixels of columns [x0, x1], in out (room for
// kCoveredRowsCapacity), as CoveredRows.h writes them with rows counted from firstRow; returns
// their number. Only the rows where the triangle meets the columns are visited (a long thin
// triangle crossing a tile touches a few of its rows): 78% of the rows visited in the power
// plant were empty.
constexpr int kCoveredRowsCapacity = kTileSize + raster::kCoveredRowsSlack;
int coverTriangle(const SetupTriangle& t, int x0, int y0, int x1, int y1, raster::CoveredRow* out,
                  int& firstRow) {
  int64_t e[3], stepX[3], stepY[3];
  edgeValues(t, x0, y0, e);
  edgeSteps(t, stepX, stepY);
  int64_t first, last;
  raster::rowRange(e, stepX, stepY, t.edgeBias, x1 - x0, y1 - y0, first, last);
  if (first > last) return 0;
  for (int i = 0; i < 3; ++i) e[i] += first * stepY[i];
  firstRow = y0 + int(first);
  return raster::coveredRows(e, stepX, stepY, t.edgeBias, x1 - x0, int(last - first + 1), out);
}

// Shades the pixels of the triangle that spans(row) hands to row(y, first, last), one row's
// run of covered pixels at a time, and pushes the fragments to out. (originX, originY) is a
// pixel near them all (the tile's corner), from which the SIMD path steps the edge values.
// kGeometry: also each fragment's eye-space normal (eyeRotation: the view's), pushed beside it.
template <bool kGeometry, class Out, class Spans>
void shadeTriangle(const SetupTriangle& t, const raster::FragmentShader& shader, int width,
                   bool simdShading, int originX, int originY, ShadeScratch& scratch,
                   const glm::mat3& eyeRotation, Out& out, Spans&& spans) {
  int64_t stepX[3], stepY[3];
  edgeSteps(t, stepX, stepY);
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
  auto shadeAt = [&](int64_t r0, int64_t r1, int64_t r2) __attribute__((always_inline)) {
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

  // The geometry capture's normal: the vertex normals turned into eye space once per triangle,
  // interpolated perspective-correct from the exact edge values, so the scalar and SIMD paths
  // (and any thread count) give the same bits.
  glm::vec3 eyeNormal[3];
  if constexpr (kGeometry)
    for (int i = 0; i < 3; ++i) eyeNormal[i] = eyeRotation * t.normal[i];
  auto normalAt = [&](int64_t r0, int64_t r1, int64_t r2) {
    const glm::vec3 b{float(r0), float(r1), float(r2)};
    const float s = 1.0f / glm::dot(b, invW);
    const glm::vec3 l = b * invW * s;
    return encodeOctahedral(l.x * eyeNormal[0] + l.y * eyeNormal[1] + l.z * eyeNormal[2]);
  };

  // The SIMD path's inputs (SpanShader.h): the triangle's, set up here; the material's, by
  // the shader; the buffers, per tile.
  raster::SpanTriangle spanTriangle;
  const raster::SpanShading& spanShading = material.span;
  raster::SpanInput& spanIn = scratch.in;
  raster::SpanResult& spanOut = scratch.out;
  uint32_t* spanPixels = scratch.pixels;
  // Shades the fragments gathered so far and hands them on.
  auto flushSpan = [&] {
    if (!spanIn.n) return;
    const uint64_t t0 = scratch.timed ? shadeTicks() : 0;
    raster::shadeSpan(spanTriangle, spanShading, spanIn, spanOut);
    if (scratch.timed) scratch.ticks += shadeTicks() - t0, scratch.fragments += uint64_t(spanIn.n);
    for (int k = 0; k < spanIn.n; ++k) {
      const PixelFragment pf{spanPixels[k], Fragment{spanOut.rgba[k], spanOut.depth[k]}};
      if constexpr (kGeometry) {
        int64_t e[3];
        for (int i = 0; i < 3; ++i)
          e[i] = spanTriangle.origin[i] + int64_t(spanIn.dx[k]) * stepX[i] +
                 int64_t(spanIn.dy[k]) * stepY[i];
        out.push(pf, normalAt(e[0], e[1], e[2]));
      } else {
        out.push(pf);
      }
    }
    spanIn.n = 0;
  };
  setUpSpan(t, spanTriangle);
  edgeValues(t, originX, originY, spanTriangle.origin);
  for (int i = 0; i < 3; ++i) spanTriangle.stepX[i] = stepX[i], spanTriangle.stepY[i] = stepY[i];
  const bool simd = simdShading && material.spanReady;
  spans([&](int y, int first, int last) {
    const int n = last - first + 1;
    const uint32_t pixel = uint32_t(y) * uint32_t(width) + uint32_t(first);
    if (simd) {
      // The row's fragments as offsets from the origin, whose exact edge values the shader
      // steps from. (Writing whole vectors' worth past the row's end measured slower: most
      // rows hold one or two fragments.)
      const int q = spanIn.n;
      const int32_t dx = first - originX, dy = y - originY;
      for (int j = 0; j < n; ++j) {
        spanPixels[q + j] = pixel + uint32_t(j);
        spanIn.dx[q + j] = dx + j;
        spanIn.dy[q + j] = dy;
      }
      spanIn.n = q + n;
      if (spanIn.n >= raster::kMaxSpan) flushSpan();
      return;
    }
    // The exact edge values at the row's first pixel centre, whichever rows spans() hands
    // over (computed afresh: from one corner of the screen they could overflow 64 bits).
    int64_t e[3];
    edgeValues(t, first, y, e);
    int64_t r0 = e[0], r1 = e[1], r2 = e[2];
    for (int k = 0; k < n; ++k) {
      if constexpr (kGeometry)
        out.push(PixelFragment{pixel + uint32_t(k), shadeAt(r0, r1, r2)}, normalAt(r0, r1, r2));
      else
        out.push(PixelFragment{pixel + uint32_t(k), shadeAt(r0, r1, r2)});
      r0 += stepX[0], r1 += stepX[1], r2 += stepX[2];
    }
  });
  flushSpan();
}

// Asks for the cache lines of a set-up triangle that is about to be read: the first, its
// coverage, or (to shade it) both.
void prefetchTriangle(const SetupTriangle* t, bool shading) {
  __builtin_prefetch(t);
  if (shading) __builtin_prefetch(reinterpret_cast<const char*>(t) + 64);
}

// A tile's coverage, found in the frame's first pass and kept for its later ones, so that
// they shade without finding it again (finding it was half of the power plant's main
// render). For each triangle of the tile's bin that covers a pixel of the tile: its index in
// the bin, its number of rows, then per row (y << 16 | first << 8 | last), relative to the
// tile's corner. At most 4 bytes per row of fragments plus 8 per triangle: less than the
// fragments' own 8 bytes each in the LFB.
struct TileCoverage {
  std::vector<uint32_t> words;
};
static_assert(kTileSize <= 256, "a tile's rows and columns are kept in 8 bits each");
static_assert(kTileSize <= raster::kMaxSpan, "a row of a tile fits the span shader's buffers");

// One pass over one tile, on one thread; kGeometry: a geometry capture's shaded pass.
template <bool kGeometry>
class TilePass {
 public:
  TilePass(const Geometry& g, const raster::FragmentShader& shader, CaptureSink& sink, int pass,
           const RasterOptions& options, size_t tile, std::vector<uint32_t>* kept,
           const glm::mat3& eyeRotation)
      : mG(g),
        mShader(shader),
        mOptions(options),
        mEyeRotation(eyeRotation),
        mCountsOnly(sink.passCountsOnly(pass)),
        mFragmentBatch(sink, pass),
        mRunBatch(sink, pass),
        mScratch(mCountsOnly ? nullptr : std::make_unique<ShadeScratch>()),
        mTx0(int(tile % size_t(g.tilesX)) * kTileSize),
        mTy0(int(tile / size_t(g.tilesX)) * kTileSize),
        mTx1(std::min(mTx0 + kTileSize, g.width) - 1),
        mTy1(std::min(mTy0 + kTileSize, g.height) - 1),
        mBin(g.bins[tile]),
        mKept(kept) {
    if (mKept) mKept->clear();  // last frame's, if the workspace is kept
    if (mScratch) mScratch->timed = options.timeShading;
  }

  // The span shader's time and fragments in this pass (RasterOptions::timeShading).
  uint64_t timedTicks() const { return mScratch ? mScratch->ticks : 0; }
  uint64_t timedFragments() const { return mScratch ? mScratch->fragments : 0; }

  // Finds the tile's coverage, triangle by triangle of its bin, and keeps it if asked.
  // (This and replay() are out of line: sharing one function, either one's changes moved the
  // other's speed by a tenth.)
  __attribute__((noinline)) uint64_t find() {
    const int tx0 = mTx0, ty0 = mTy0, tx1 = mTx1, ty1 = mTy1;
    uint64_t fragments = 0;
    for (size_t index = 0; index < mBin.size(); ++index) {
      // Two triangles ahead: the bin's pointers lead all over the set-up's memory.
      if (index + 2 < mBin.size()) prefetchTriangle(mBin[index + 2], !mCountsOnly);
      const SetupTriangle& t = *mBin[index];
      const int x0 = std::max(int(t.minX), tx0), x1 = std::min(int(t.maxX), tx1);
      const int y0 = std::max(int(t.minY), ty0), y1 = std::min(int(t.maxY), ty1);
      raster::CoveredRow covered[kCoveredRowsCapacity];
      int firstRow = 0;
      const int n = coverTriangle(t, x0, y0, x1, y1, covered, firstRow);
      if (!n) continue;  // no pixel of this tile: nothing to count, shade or keep
      // Each covered row's y, first and last pixel.
      auto at = [&](int k, int& y, int& first, int& last) {
        y = firstRow + raster::coveredRowIndex(covered[k]);
        first = x0 + raster::coveredRowFirst(covered[k]);
        last = x0 + raster::coveredRowLast(covered[k]);
      };
      if (mKept) {
        const size_t begin = mKept->size();
        mKept->resize(begin + 2 + size_t(n));
        uint32_t* words = mKept->data() + begin;
        words[0] = uint32_t(index);
        words[1] = uint32_t(n);
        for (int k = 0; k < n; ++k) {
          int y, first, last;
          at(k, y, first, last);
          words[2 + k] =
              uint32_t(y - ty0) << 16 | uint32_t(first - tx0) << 8 | uint32_t(last - tx0);
        }
      }
      if (mCountsOnly) {
        for (int k = 0; k < n; ++k) {
          int y, first, last;
          at(k, y, first, last);
          fragments += uint64_t(last - first + 1);
          countRun(y, first, last);
        }
      } else {
        shadeTriangle<kGeometry>(t, mShader, mG.width, mOptions.simdShading, tx0, ty0, *mScratch,
                                 mEyeRotation, mFragmentBatch, [&](auto&& row) {
                                   for (int k = 0; k < n; ++k) {
                                     int y, first, last;
                                     at(k, y, first, last);
                                     fragments += uint64_t(last - first + 1);
                                     row(y, first, last);
                                   }
                                 });
      }
    }
    mFragments = fragments;
    return finish();
  }

  // Shades (or counts) the coverage an earlier pass kept for this tile.
  __attribute__((noinline)) uint64_t replay(const std::vector<uint32_t>& words) {
    // Locals, not members, in the loops: the sink's calls would make the compiler reload them.
    const int tx0 = mTx0, ty0 = mTy0;
    uint64_t fragments = 0;
    for (size_t w = 0; w < words.size();) {
      const SetupTriangle& t = *mBin[words[w]];
      const uint32_t rows = words[w + 1];
      const uint32_t* span = &words[w + 2];
      w += 2 + rows;
      // The next triangle, whose index is known a triangle ahead: its set-up is rarely still
      // in cache after the counting pass.
      if (w < words.size()) prefetchTriangle(mBin[words[w]], !mCountsOnly);
      auto replayRows = [&](auto&& row) {
        for (uint32_t k = 0; k < rows; ++k) {
          const int first = tx0 + int(span[k] >> 8 & 0xff);
          const int last = tx0 + int(span[k] & 0xff);
          fragments += uint64_t(last - first + 1);
          row(ty0 + int(span[k] >> 16), first, last);
        }
      };
      if (mCountsOnly)
        replayRows([this](int y, int first, int last) { countRun(y, first, last); });
      else
        shadeTriangle<kGeometry>(t, mShader, mG.width, mOptions.simdShading, mTx0, mTy0, *mScratch,
                                 mEyeRotation, mFragmentBatch, replayRows);
    }
    mFragments = fragments;
    return finish();
  }

 private:
  // A counting pass's run of covered pixels, handed to the sink in batches.
  void countRun(int y, int first, int last) {
    mRunBatch.push(
        PixelRun{uint32_t(y) * uint32_t(mG.width) + uint32_t(first), uint32_t(last - first + 1)});
  }

  uint64_t finish() {
    mFragmentBatch.flush();
    mRunBatch.flush();
    return mFragments;
  }

  const Geometry& mG;
  const raster::FragmentShader& mShader;
  const RasterOptions& mOptions;
  const glm::mat3& mEyeRotation;
  const bool mCountsOnly;
  std::conditional_t<kGeometry, GeometryBatch, Batch<PixelFragment>> mFragmentBatch;
  Batch<PixelRun> mRunBatch;
  const std::unique_ptr<ShadeScratch> mScratch;
  const int mTx0, mTy0, mTx1, mTy1;
  const std::vector<const SetupTriangle*>& mBin;
  std::vector<uint32_t>* const mKept;
  uint64_t mFragments = 0;
};

// Runs one pass over every tile. keep, when given, is filled with the coverage this pass
// finds; replay, when given, is the coverage to shade instead of finding it.
template <bool kGeometry>
uint64_t runPass(const Geometry& g, const raster::FragmentShader& shader, CaptureSink& sink,
                 int pass, const RasterOptions& options, std::vector<TileCoverage>* keep,
                 const std::vector<TileCoverage>* replay, const glm::mat3& eyeRotation,
                 std::atomic<uint64_t>& ticksTotal, std::atomic<uint64_t>& fragmentsTotal) {
  const size_t tiles = g.bins.size();
  std::atomic<uint64_t> fragments{0};
  std::atomic<size_t> done{0};
  tbb::parallel_for(
      tbb::blocked_range<size_t>(0, tiles, 1),
      [&](const tbb::blocked_range<size_t>& range) {
        for (size_t tile = range.begin(); tile != range.end(); ++tile) {
          TilePass<kGeometry> tilePass(g, shader, sink, pass, options, tile,
                                       keep ? &(*keep)[tile].words : nullptr, eyeRotation);
          fragments += replay ? tilePass.replay((*replay)[tile].words) : tilePass.find();
          if (options.timeShading) {
            ticksTotal += tilePass.timedTicks();
            fragmentsTotal += tilePass.timedFragments();
          }
          const size_t finished = ++done;
          if (options.progress) options.progress(double(finished) / double(tiles));
        }
      },
      tbb::simple_partitioner());
  return fragments.load();
}

}  // namespace

class RasterWorkspace {
 public:
  Geometry geometry;
  std::vector<TileCoverage> coverage;  // per tile
};

std::shared_ptr<RasterWorkspace> makeRasterWorkspace() {
  return std::make_shared<RasterWorkspace>();
}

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
  std::atomic<uint64_t> shadeTicksTotal{0}, shadedFragments{0};
  const auto clockStart = std::chrono::steady_clock::now();
  const uint64_t ticksStart = shadeTicks();
  arena.execute([&] {
    auto start = util::Clock::now();
    RasterWorkspace local;
    RasterWorkspace& work = options.workspace ? *options.workspace : local;
    Geometry& g = work.geometry;
    raster::setupGeometry(scene, view, options.width, options.height, options.cull, g);
    stats.stages.push_back({"geometry", msSince(start)});
    stats.trianglesSubmitted = g.stats.submitted;
    stats.trianglesRejected = g.stats.rejected;
    stats.trianglesClipped = g.stats.clipped;
    stats.trianglesRasterized = g.triangleCount;

    const raster::FragmentShader shader(scene, options.shading);
    const int passes = sink.passCount();
    const bool geometry = sink.capturesGeometry();
    const glm::mat3 eyeRotation(view.camera.viewMatrix());
    // With more than one pass, the first finds the coverage and the others replay it.
    std::vector<TileCoverage>& coverage = work.coverage;
    if (passes > 1) coverage.resize(g.bins.size());
    for (int pass = 0; pass < passes; ++pass) {
      // The sink's own work between passes (a prefix sum, an allocation) is the sink's to time.
      sink.beginPass(pass, options.width, options.height);
      start = util::Clock::now();
      std::vector<TileCoverage>* keep = passes > 1 && pass == 0 ? &coverage : nullptr;
      const std::vector<TileCoverage>* replay = pass > 0 ? &coverage : nullptr;
      // Only a geometry capture's shaded passes compute normals; every other pass runs the
      // code it always did.
      stats.fragmentsPerPass.push_back(
          geometry && !sink.passCountsOnly(pass)
              ? runPass<true>(g, shader, sink, pass, options, keep, replay, eyeRotation,
                              shadeTicksTotal, shadedFragments)
              : runPass<false>(g, shader, sink, pass, options, keep, replay, eyeRotation,
                               shadeTicksTotal, shadedFragments));
      stats.stages.push_back(
          {passes == 1 ? "raster" : "raster pass " + std::to_string(pass + 1), msSince(start)});
      sink.endPass(pass);
    }
  });
  if (options.timeShading) {
    const double ticks = double(shadeTicks() - ticksStart);
    const double msPerTick = ticks > 0.0 ? msSince(clockStart) / ticks : 0.0;
    stats.shadeThreadMs = double(shadeTicksTotal.load()) * msPerTick;
    stats.shadedFragments = shadedFragments.load();
  }
  return stats;
}

const char* toString(Shading shading) {
  switch (shading) {
    case Shading::Lit: return "lit";
    case Shading::Unlit: return "unlit";
    case Shading::Uv: return "uv";
    case Shading::Normal: return "normal";
    case Shading::Constant: return "constant";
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
