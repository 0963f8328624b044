// The GL backend against the CPU backend on small views of thesis scenes, for every layout and
// technique the GL backend runs: the images are bit-identical, the per-pixel fragment counts
// equal, and the fragments read back from the GPU are the CPU's, fragment by fragment; the
// compute resolve equals the fragment resolve to the bit. (GL's native rasterization, the one
// option that is not exact, is held to a tolerance.) Figures are printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <ostream>
#include <vector>

#include "GlTestSupport.h"
#include "ImageExpect.h"
#include "TestScenes.h"
#include "deepimage/Composite.h"
#include "deepimage/DataPaths.h"
#include "deepimage/DepthComplexity.h"
#include "deepimage/Error.h"
#include "deepimage/Lfb.h"
#include "deepimage/SceneLibrary.h"
#include "deepimage/Technique.h"
#include "util/ImageCompare.h"

namespace deepimage {
namespace {

constexpr int kW = 64;
constexpr int kH = 48;

// A view captured by the CPU backend, which the GL tests compare against.
struct CpuCapture {
  std::unique_ptr<Lfb> lfb;
  LfbStats stats;
};
CpuCapture captureOnCpu(const Scene& scene, const View& view, int width, int height,
                        LfbLayout layout = LfbLayout::Linearized, const LfbOptions& lo = {}) {
  RasterOptions raster;
  raster.width = width;
  raster.height = height;
  CpuCapture c{makeLfb(layout, lo), {}};
  c.stats = captureLfb(*c.lfb, scene, view, raster);
  return c;
}

struct Agreement {
  size_t pixels = 0;
  size_t within = 0;  // every channel within 1/255
  size_t equal = 0;   // bit-identical
  float maxError = 0.0f;
  size_t countMismatches = 0;
};

Agreement compare(const Image& cpu, const std::vector<uint32_t>& cpuCounts, const GlFrame& gl) {
  Agreement a;
  a.pixels = cpu.pixels.size();
  EXPECT_EQ(gl.image.pixels.size(), a.pixels);
  EXPECT_EQ(gl.counts.size(), cpuCounts.size());
  if (gl.image.pixels.size() != a.pixels || gl.counts.size() != cpuCounts.size()) return a;
  // 1/255 plus float slack: both sides quantise the same fragments to 8 bits.
  const util::PixelAgreement pa = util::pixelAgreement(cpu, gl.image, 1.0f / 255.0f);
  a.within = pa.within;
  a.equal = pa.identical;
  a.maxError = pa.maxDifference;
  for (size_t p = 0; p < a.pixels; ++p) a.countMismatches += cpuCounts[p] != gl.counts[p];
  return a;
}

// Every fragment of the GL capture, read back, against the CPU's LFB: the same lists once each
// is put in the total order (the layouts store them in different orders).
void expectSameFragments(GlRenderer& gl, const GlRenderOptions& go, const GlFrame& frame,
                         const Lfb& cpu) {
  DeepImage fromGpu = gl.readDeepImage(go, frame);
  DeepImage fromCpu = cpu.toDeepImage();
  fromGpu.sortPixels();
  fromCpu.sortPixels();
  EXPECT_EQ(fromGpu.offsets(), fromCpu.offsets()) << "per-pixel counts differ";
  if (fromGpu.offsets() != fromCpu.offsets()) return;
  size_t differing = 0;
  std::string first;  // the first few, to say what differs
  for (size_t p = 0; p < fromCpu.pixelCount(); ++p) {
    const auto g = fromGpu.pixel(p), c = fromCpu.pixel(p);
    for (size_t i = 0; i < c.size(); ++i) {
      if (g[i] == c[i] || ++differing > 3) continue;
      char buf[160];
      std::snprintf(buf, sizeof buf, "\n  pixel %zu #%zu: GL depth %.9g rgba %08x, CPU %.9g %08x",
                    p, i, double(g[i].depth), g[i].rgba, double(c[i].depth), c[i].rgba);
      first += buf;
    }
  }
  EXPECT_EQ(differing, 0u) << "of " << fromCpu.fragments().size() << " fragments" << first;
}

bool glRuns(LfbLayout layout, const Technique& t) {
  ResolveOptions ro;
  ro.technique = t;
  try {
    checkGlSupport(layout, ro);
    return true;
  } catch (const Error&) {
    return false;
  }
}

// How much of the layout x technique grid a view runs. Shader compiles dominate on llvmpipe
// and grow with MAX_FRAGS, so shallow views run the whole grid and deep ones a cross of it.
enum class Coverage {
  Every,       // every layout x every technique
  Cross,       // every technique on linearized, BMA-RBS-L on every layout
  Linearized,  // every technique on linearized (the heaviest capture)
};

struct SceneView {
  std::string scene, view;
  Coverage coverage;
};
// Names the parameter in test listings (ctest's names), not as "72-byte object <...>".
void PrintTo(const SceneView& v, std::ostream* os) {
  *os << v.scene << " " << v.view;
}

class GlBackend : public ::testing::TestWithParam<SceneView> {};

TEST_P(GlBackend, MatchesCpuOnEveryLayoutAndTechnique) {
  GlRenderer& gl = test::sharedGlRenderer();
  const std::string name = GetParam().scene + " " + GetParam().view;
  std::string missing;
  const std::optional<Scene> loaded = test::sceneIfDataPresent(GetParam().scene, missing);
  if (!loaded) GTEST_SKIP() << "data missing: " << missing;
  const Scene& scene = *loaded;
  const View* found = scene.findView(GetParam().view);
  ASSERT_NE(found, nullptr);
  const View& view = *found;
  const auto start = std::chrono::steady_clock::now();
  int combos = 0;
  RasterOptions raster;
  raster.width = kW;
  raster.height = kH;
  for (LfbLayout layout : kAllLfbLayouts) {
    const Coverage coverage = GetParam().coverage;
    if (coverage == Coverage::Linearized && layout != LfbLayout::Linearized) continue;
    LfbOptions lo;
    lo.predictedFragments = 64;  // linked layouts grow and render again, on both backends
    // Few layers, so the brute force overflow policy (keep the nearest) is exercised too.
    lo.bruteForceLayers = 8;
    // One capture per layout on each backend, then every technique resolves it.
    const auto cpu = makeLfb(layout, lo);
    captureLfb(*cpu, scene, view, raster);
    const std::vector<uint32_t> cpuCounts = pixelCounts(*cpu);
    GlRenderOptions go;
    go.width = kW;
    go.height = kH;
    go.layout = layout;
    go.lfb = lo;
    GlFrame frame = gl.capture(scene, view, go);
    EXPECT_GT(frame.lfb.fragments, 0u);
    {
      SCOPED_TRACE(std::string(toString(layout)) + " deep read-back");
      expectSameFragments(gl, go, frame, *cpu);
    }
    bool sortedInPlace = false;
    for (const Technique& t : allTechniques(true)) {
      if (!glRuns(layout, t)) continue;
      // PRESORT on every layout of tori and the linearized layout of planes.
      if (t.presort && GetParam().scene != "tori" &&
          (GetParam().scene != "planes" || layout != LfbLayout::Linearized))
        continue;
      if (coverage != Coverage::Every && layout != LfbLayout::Linearized && t.name() != "BMA-RBS-L")
        continue;
      for (CompositeOperator op : {CompositeOperator::Over, CompositeOperator::Under}) {
        // Under on one technique per layout is enough: the compositing code is shared.
        if (op == CompositeOperator::Under && t.name() != "BMA-RBS-L") continue;
        SCOPED_TRACE(std::string(toString(layout)) + " " + t.name() +
                     (op == CompositeOperator::Under ? " under" : " over"));
        ResolveOptions ro;
        ro.technique = t;
        ro.op = op;
        const Image cpuImage = resolveLfb(*cpu, scene.background, ro);
        go.resolve = ro;
        go.resolveStage = GlResolveStage::Fragment;
        gl.resolve(scene.background, go, frame);
        const Agreement a = compare(cpuImage, cpuCounts, frame);
        // The compute resolve runs the same per-pixel code (BMA through interval lists, not the
        // stencil buffer): the same image to the bit, and the same intervals.
        GlFrame computed = frame;
        go.resolveStage = GlResolveStage::Compute;
        gl.resolve(scene.background, go, computed);
        EXPECT_TRUE(test::sameImage(frame.image, computed.image, "compute"))
            << "the compute resolve differs";
        EXPECT_EQ(computed.resolve.intervalPixels, frame.resolve.intervalPixels);
        EXPECT_EQ(computed.resolve.sortedPixels, frame.resolve.sortedPixels);
        std::printf(
            "  %-14s %-13s %-10s %-5s identical %7.3f%%  max error %.4f  count mismatches %zu  "
            "fragments %llu\n",
            name.c_str(), toString(layout), t.name().c_str(),
            op == CompositeOperator::Under ? "under" : "over",
            100.0 * double(a.equal) / double(a.pixels), a.maxError, a.countMismatches,
            static_cast<unsigned long long>(frame.lfb.fragments));
        EXPECT_EQ(a.equal, a.pixels) << "pixels differ from the CPU's; max error " << a.maxError;
        EXPECT_EQ(a.countMismatches, 0u);
        // Until RBS-G sorts the lists in place (on each backend its own way), the templates
        // see the same lists and sort the same pixels.
        if (t.presort && !sortedInPlace) {
          ResolveStats cpuStats;
          resolveLfb(*cpu, scene.background, ro, &cpuStats);
          EXPECT_EQ(frame.resolve.presortedPixels, cpuStats.presortedPixels);
          // (The compute resolve ran second: after RBS-G's, the lists are sorted.)
          if (t.sort != SortKind::RegisterBlockGlobal) {
            EXPECT_EQ(computed.resolve.presortedPixels, cpuStats.presortedPixels);
          }
        }
        sortedInPlace = sortedInPlace || t.sort == SortKind::RegisterBlockGlobal;
        ++combos;
      }
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("  %s: %d combinations in %.1f s (CPU and GL, llvmpipe)\n", name.c_str(), combos, s);
}

INSTANTIATE_TEST_SUITE_P(ThesisScenes, GlBackend,
                         ::testing::Values(SceneView{"tori", "default", Coverage::Every},
                                           SceneView{"grids", "oblique", Coverage::Every},
                                           SceneView{"fence", "default", Coverage::Every},
                                           SceneView{"atrium", "v1", Coverage::Every},
                                           SceneView{"planes", "rev", Coverage::Cross},
                                           SceneView{"powerplant", "v1", Coverage::Cross},
                                           SceneView{"hairball", "fwd", Coverage::Linearized}),
                         [](const auto& param) {
                           return param.param.scene + "_" + param.param.view;
                         });

// At 160x90 one atrium v1 fragment's lit blue lies next to an sRGB code threshold: while the
// shading's dot products summed in the driver's order (GLSL's dot()), GL stored it one code
// lower than the CPU. Every fragment of the view is the CPU's, fragment by fragment.
TEST(GlBackendOptions, AtriumAt160x90CapturesTheCpusFragments) {
  GlRenderer& gl = test::sharedGlRenderer();
  std::string missing;
  const std::optional<Scene> scene = test::sceneIfDataPresent("atrium", missing);
  if (!scene) GTEST_SKIP() << "data missing: " << missing;
  const View* view = scene->findView("v1");
  ASSERT_NE(view, nullptr);
  const CpuCapture cpu = captureOnCpu(*scene, *view, 160, 90);
  GlRenderOptions go;
  go.width = 160;
  go.height = 90;
  const GlFrame frame = gl.capture(*scene, *view, go);
  EXPECT_EQ(frame.lfb.fragments, cpu.stats.fragments);
  expectSameFragments(gl, go, frame, *cpu.lfb);
}

// MAX_FRAGS keeps the nearest fragments on both backends, and early exit stops at the same
// fragment, so even these inexact resolves agree.
TEST(GlBackendOptions, MaxFragsAndEarlyExitMatchCpu) {
  GlRenderer& gl = test::sharedGlRenderer();
  const Scene scene = makeLibraryScene("smoke", DataPaths::fromEnvironment());
  const View& view = scene.views.front();
  const auto cpu = captureOnCpu(scene, view, kW, kH).lfb;
  const std::vector<uint32_t> cpuCounts = pixelCounts(*cpu);
  GlRenderOptions go;
  go.width = kW;
  go.height = kH;
  GlFrame frame = gl.capture(scene, view, go);
  for (const char* name : {"BASE-IS", "BMA-IMS", "BMA-RBS-L"}) {
    for (int variant = 0; variant < 2; ++variant) {
      ResolveOptions ro;
      ro.technique = parseTechnique(name);
      if (variant == 0) {
        ro.maxFrags = 20;
      } else {
        ro.op = CompositeOperator::Under;
        ro.earlyExitVisibility = 0.2f;
      }
      SCOPED_TRACE(std::string(name) + (variant == 0 ? " max-frags 20" : " early exit 0.2"));
      ResolveStats cpuStats;
      const Image cpuImage = resolveLfb(*cpu, scene.background, ro, &cpuStats);
      go.resolve = ro;
      gl.resolve(scene.background, go, frame);
      const Agreement a = compare(cpuImage, cpuCounts, frame);
      std::printf("  smoke %-10s %-15s identical %7.3f%%  max error %.4f\n", name,
                  variant == 0 ? "max-frags 20" : "early exit 0.2",
                  100.0 * double(a.equal) / double(a.pixels), a.maxError);
      EXPECT_EQ(a.equal, a.pixels) << "pixels differ from the CPU's; max error " << a.maxError;
      EXPECT_EQ(a.countMismatches, 0u);
      if (variant == 0) {
        EXPECT_GT(frame.resolve.droppedFragments, 0u);
        // Counts agree exactly here, so the drops do too.
        EXPECT_EQ(frame.resolve.droppedPixels, cpuStats.droppedPixels);
      }
      // The compute resolve caps and exits at the same fragments (BMA bins by the capped
      // count, as the mask pass does).
      GlFrame computed = frame;
      go.resolveStage = GlResolveStage::Compute;
      gl.resolve(scene.background, go, computed);
      go.resolveStage = GlResolveStage::Fragment;
      EXPECT_TRUE(test::sameImage(frame.image, computed.image, "compute"))
          << "the compute resolve differs";
      EXPECT_EQ(computed.resolve.droppedFragments, frame.resolve.droppedFragments);
    }
  }
}

// GL's own rasterization and interpolation (--gl-interpolation native): equal to within
// rounding, and coverage equal except near edges, where GL snaps vertices to 1/256 pixel and
// the CPU to 1/16384 (smoke's overlapping billboards: 1% of pixels at 64x48).
TEST(GlBackendOptions, NativeInterpolationIsWithinTolerance) {
  GlRenderer& gl = test::sharedGlRenderer();
  for (const char* name : {"tori", "smoke", "planes"}) {
    const Scene scene = makeLibraryScene(name, DataPaths::fromEnvironment());
    const View& view = scene.views.back();
    RasterOptions raster;
    raster.width = kW;
    raster.height = kH;
    const auto cpu = makeLfb(LfbLayout::Linearized);
    captureLfb(*cpu, scene, view, raster);
    const std::vector<uint32_t> cpuCounts = pixelCounts(*cpu);
    GlRenderOptions go;
    go.width = kW;
    go.height = kH;
    go.exactInterpolation = false;
    const GlFrame frame = gl.render(scene, view, go);
    const Agreement a = compare(resolveLfb(*cpu, scene.background, {}), cpuCounts, frame);
    std::printf(
        "  native %-8s %-8s within 1/255: %7.3f%%  identical %7.3f%%  count mismatches %zu\n", name,
        view.name.c_str(), 100.0 * double(a.within) / double(a.pixels),
        100.0 * double(a.equal) / double(a.pixels), a.countMismatches);
    EXPECT_GE(double(a.within) / double(a.pixels), 0.99) << name;
    EXPECT_LT(double(a.countMismatches) / double(a.pixels), 0.02) << name;
  }
}

// Culling: a counter-clockwise (front-facing) triangle survives back-face culling and is
// culled as a front face, on both backends (the GL backend flips window y with glClipControl).
TEST(GlBackendOptions, CullingMatchesCpu) {
  GlRenderer& gl = test::sharedGlRenderer();
  const Scene scene =
      test::triangleScene({{4.0f, 4.0f, 0.0f}, {40.0f, 8.0f, 0.0f}, {20.0f, 40.0f, 0.0f}},
                          {0, 1, 2}, glm::vec4(1.0f, 0.5f, 0.25f, 0.5f));
  const View view = test::pixelView(kW, kH);
  for (CullMode cull : {CullMode::None, CullMode::Back, CullMode::Front}) {
    SCOPED_TRACE(toString(cull));
    RasterOptions raster;
    raster.width = kW;
    raster.height = kH;
    raster.cull = cull;
    const auto cpu = makeLfb(LfbLayout::Linearized);
    const LfbStats stats = captureLfb(*cpu, scene, view, raster);
    GlRenderOptions go;
    go.width = kW;
    go.height = kH;
    go.cull = cull;
    const GlFrame frame = gl.render(scene, view, go);
    EXPECT_EQ(frame.lfb.fragments, stats.fragments);
    EXPECT_EQ(stats.fragments == 0, cull == CullMode::Front);
    const Image cpuImage = resolveLfb(*cpu, scene.background, {});
    EXPECT_TRUE(test::sameImage(cpuImage, frame.image));
  }
}

// The counts' summary reduced on the GPU (what a frame reads back instead of every count)
// agrees with the counts themselves and with the CPU's capture, including the brute force's
// dropped fragments; a frame that reads no counts resolves to the same image, PRESORT and the
// deep read-back included.
TEST(GlBackendOptions, CountSummaryMatchesTheCounts) {
  GlRenderer& gl = test::sharedGlRenderer();
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  const View& view = scene.views.front();
  for (LfbLayout layout : kAllLfbLayouts) {
    SCOPED_TRACE(toString(layout));
    LfbOptions lo;
    lo.bruteForceLayers = 4;
    const CpuCapture captured = captureOnCpu(scene, view, kW, kH, layout, lo);
    Lfb* cpu = captured.lfb.get();
    const LfbStats& cpuStats = captured.stats;
    GlRenderOptions go;
    go.width = kW;
    go.height = kH;
    go.layout = layout;
    go.lfb = lo;
    go.resolve.technique = parseTechnique("BMA-IS+PRESORT");
    GlFrame withCounts = gl.capture(scene, view, go);
    gl.resolve(scene.background, go, withCounts);
    EXPECT_EQ(withCounts.lfb.fragments, cpuStats.fragments);
    EXPECT_EQ(withCounts.lfb.droppedFragments, cpuStats.droppedFragments);
    EXPECT_EQ(withCounts.lfb.droppedPixels, cpuStats.droppedPixels);
    if (layout == LfbLayout::BruteForce) {
      EXPECT_GT(cpuStats.droppedFragments, 0u);
    }
    uint32_t peak = 0;
    uint64_t covered = 0, sum = 0;
    std::vector<uint64_t> intervals;
    for (uint32_t c : withCounts.counts) {
      sum += c;
      if (!c) continue;
      peak = std::max(peak, c);
      ++covered;
      if (intervals.size() <= bmaInterval(c)) intervals.resize(bmaInterval(c) + 1, 0);
      ++intervals[bmaInterval(c)];
    }
    EXPECT_EQ(sum, withCounts.lfb.fragments);
    EXPECT_EQ(withCounts.resolve.peak, peak);
    EXPECT_EQ(withCounts.resolve.sortedPixels, covered);
    EXPECT_EQ(withCounts.resolve.intervalPixels, intervals);

    go.readCounts = false;
    GlFrame without = gl.capture(scene, view, go);
    EXPECT_TRUE(without.counts.empty());
    EXPECT_EQ(without.lfb.fragments, withCounts.lfb.fragments);
    expectSameFragments(gl, go, without, *cpu);
    for (GlResolveStage stage : {GlResolveStage::Fragment, GlResolveStage::Compute}) {
      go.resolveStage = stage;
      gl.resolve(scene.background, go, without);
      EXPECT_TRUE(without.image.pixels == withCounts.image.pixels) << toString(stage);
      EXPECT_EQ(without.resolve.intervalPixels, intervals);
      EXPECT_EQ(without.resolve.presortedPixels, withCounts.resolve.presortedPixels);
    }
    // A cap summarises again: what it drops, as the CPU counts it.
    ResolveOptions capped;
    capped.technique = parseTechnique("BMA-IS");
    capped.maxFrags = 3;
    ResolveStats cpuCapped;
    const Image cpuImage = resolveLfb(*cpu, scene.background, capped, &cpuCapped);
    go.resolve = capped;
    gl.resolve(scene.background, go, without);
    EXPECT_GT(cpuCapped.droppedFragments, 0u);
    EXPECT_EQ(without.resolve.droppedFragments, cpuCapped.droppedFragments);
    EXPECT_EQ(without.resolve.droppedPixels, cpuCapped.droppedPixels);
    EXPECT_TRUE(test::sameImage(cpuImage, without.image));
  }
}

// A capture that fails part way (here over its memory budget) leaves the GPU's LFB no frame's:
// resolving the frame captured before it is refused, not resolved from the wreck.
TEST(GlBackendOptions, ResolveAfterAFailedCaptureIsRefused) {
  GlRenderer& gl = test::sharedGlRenderer();
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  const View& view = scene.views.front();
  GlRenderOptions go;
  go.width = kW;
  go.height = kH;
  GlFrame frame = gl.capture(scene, view, go);
  gl.resolve(scene.background, go, frame);
  GlRenderOptions big = go;
  big.width = big.height = 1024;
  big.lfb.maxMemoryBytes = 1 << 20;
  EXPECT_THROW(gl.capture(scene, view, big), Error);
  EXPECT_THROW(gl.resolve(scene.background, go, frame), Error);
}

// The compute resolve's 8x8 tiles at a size that is not a multiple of 8: the partial tiles at
// the right and bottom edges resolve too (the CPU's image, to the bit, for every technique).
TEST(GlBackendOptions, ComputeResolveCoversPartialTiles) {
  constexpr int kOddW = 37, kOddH = 29;
  GlRenderer& gl = test::sharedGlRenderer();
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  const View& view = scene.views.front();
  const auto cpu = captureOnCpu(scene, view, kOddW, kOddH).lfb;
  const Image cpuImage = resolveLfb(*cpu, scene.background, {});
  GlRenderOptions go;
  go.width = kOddW;
  go.height = kOddH;
  go.resolveStage = GlResolveStage::Compute;
  GlFrame frame = gl.capture(scene, view, go);
  for (const char* name : {"BASE-IS", "BMA-RBS-L", "RBS-G"}) {
    SCOPED_TRACE(name);
    go.resolve.technique = parseTechnique(name);
    gl.resolve(scene.background, go, frame);
    EXPECT_TRUE(test::sameImage(cpuImage, frame.image));
  }
}

// Past 65535 work groups along one axis (GL's promised minimum, and Mesa's maximum): a
// 4100x4100 image has 65663 groups of 256 pixels, and one BMA interval holds every pixel.
// The binning, the interval's dispatch and the deep read-back spread their groups over two
// axes; each failed with GL_INVALID_VALUE before.
TEST(GlBackendOptions, DispatchesBeyondOneAxisOfWorkGroups) {
  constexpr int kSide = 4100;
  GlRenderer& gl = test::sharedGlRenderer();
  // Two overlapping triangles: every pixel of the lower left holds one or two fragments.
  const float s = float(kSide);
  const Scene scene = test::triangleScene({{0.0f, 0.0f, 0.0f},
                                           {s, 0.0f, 0.0f},
                                           {0.0f, s, 0.0f},
                                           {s, s, 0.5f},
                                           {0.0f, s * 0.25f, 0.5f},
                                           {s * 0.75f, 0.0f, 0.5f}},
                                          {0, 1, 2, 3, 4, 5}, glm::vec4(0.25f, 0.5f, 1.0f, 0.5f));
  const View view = test::pixelView(kSide, kSide);
  RasterOptions raster;
  raster.width = kSide;
  raster.height = kSide;
  const auto cpu = makeLfb(LfbLayout::Linearized);
  const LfbStats cpuStats = captureLfb(*cpu, scene, view, raster);
  ResolveOptions ro;
  ro.technique = parseTechnique("BMA-IS");
  const Image cpuImage = resolveLfb(*cpu, scene.background, ro);
  GlRenderOptions go;
  go.width = kSide;
  go.height = kSide;
  go.resolve = ro;
  go.resolveStage = GlResolveStage::Compute;
  GlFrame frame = gl.capture(scene, view, go);
  EXPECT_EQ(frame.lfb.fragments, cpuStats.fragments);
  EXPECT_GT(frame.lfb.fragments, uint64_t(kSide) * kSide / 2);
  expectSameFragments(gl, go, frame, *cpu);
  gl.resolve(scene.background, go, frame);
  ASSERT_EQ(frame.resolve.intervalPixels.size(), 1u);
  EXPECT_GT(frame.resolve.intervalPixels[0], 65535u * 64u);
  EXPECT_TRUE(test::sameImage(cpuImage, frame.image));
}

}  // namespace
}  // namespace deepimage
