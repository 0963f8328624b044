// The GL backend against the CPU backend on small views of thesis scenes, for every layout and
// technique the GL backend runs: images agree (>= 99.9% of pixels within 1/255 per channel)
// and per-pixel fragment counts are equal except where the two rasterizers' sub-pixel edge
// decisions differ (< 0.1% of pixels). Figures are printed.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "GlTestSupport.h"
#include "deepimage/DataPaths.h"
#include "deepimage/Error.h"
#include "deepimage/Lfb.h"
#include "deepimage/SceneLibrary.h"
#include "deepimage/Technique.h"

namespace deepimage {
namespace {

constexpr int kW = 64;
constexpr int kH = 48;

struct Agreement {
  size_t pixels = 0;
  size_t within = 0;  // every channel within 1/255
  float maxError = 0.0f;
  size_t countMismatches = 0;
};

Agreement compare(const Image& cpu, const std::vector<uint32_t>& cpuCounts, const GlFrame& gl) {
  Agreement a;
  a.pixels = cpu.pixels.size();
  for (size_t p = 0; p < a.pixels; ++p) {
    float e = 0.0f;
    for (int c = 0; c < 4; ++c) e = std::max(e, std::abs(cpu.pixels[p][c] - gl.image.pixels[p][c]));
    a.maxError = std::max(a.maxError, e);
    // 1/255 plus float slack: both sides quantise the same fragments to 8 bits.
    if (e <= 1.0f / 255.0f + 1e-5f) ++a.within;
    if (cpuCounts[p] != gl.counts[p]) ++a.countMismatches;
  }
  return a;
}

struct CpuResult {
  Image image;
  std::vector<uint32_t> counts;
};

CpuResult renderCpu(const Scene& scene, const View& view, LfbLayout layout, const LfbOptions& lo,
                    const ResolveOptions& ro) {
  RasterOptions raster;
  raster.width = kW;
  raster.height = kH;
  const auto lfb = makeLfb(layout, lo);
  captureLfb(*lfb, scene, view, raster);
  CpuResult r;
  r.counts.resize(lfb->pixelCount());
  for (size_t p = 0; p < r.counts.size(); ++p) r.counts[p] = lfb->count(p);
  r.image = resolveLfb(*lfb, scene.background, ro);
  return r;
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

struct SceneView {
  std::string scene, view;
};

class GlBackend : public ::testing::TestWithParam<SceneView> {};

TEST_P(GlBackend, MatchesCpuOnEveryLayoutAndTechnique) {
  GlRenderer& gl = test::sharedGlRenderer();
  const std::string name = GetParam().scene + " " + GetParam().view;
  const Scene scene = makeLibraryScene(GetParam().scene, DataPaths::fromEnvironment());
  const View* found = scene.findView(GetParam().view);
  ASSERT_NE(found, nullptr);
  const View& view = *found;
  const auto start = std::chrono::steady_clock::now();
  int combos = 0;
  for (LfbLayout layout : kAllLfbLayouts) {
    LfbOptions lo;
    lo.predictedFragments = 64;  // linked layouts grow and render again, on both backends
    // Few layers, so the brute force overflow policy (keep the nearest) is exercised too.
    lo.bruteForceLayers = 8;
    std::vector<Technique> techniques = allTechniques(false);
    for (const Technique& t : techniques) {
      if (!glRuns(layout, t)) continue;
      for (CompositeOperator op : {CompositeOperator::Over, CompositeOperator::Under}) {
        // Under on one technique per layout is enough: the compositing code is shared.
        if (op == CompositeOperator::Under && t.name() != "BMA-RBS-L") continue;
        SCOPED_TRACE(std::string(toString(layout)) + " " + t.name() +
                     (op == CompositeOperator::Under ? " under" : " over"));
        ResolveOptions ro;
        ro.technique = t;
        ro.op = op;
        const CpuResult cpu = renderCpu(scene, view, layout, lo, ro);
        GlRenderOptions go;
        go.width = kW;
        go.height = kH;
        go.layout = layout;
        go.lfb = lo;
        go.resolve = ro;
        const GlFrame frame = gl.render(scene, view, go);
        const Agreement a = compare(cpu.image, cpu.counts, frame);
        const double within = double(a.within) / double(a.pixels);
        const double mismatched = double(a.countMismatches) / double(a.pixels);
        std::printf("  %-14s %-13s %-10s %-5s within 1/255: %7.3f%%  max error %.4f  count "
                    "mismatches: %zu (%.3f%%)  fragments %llu\n",
                    name.c_str(), toString(layout), t.name().c_str(),
                    op == CompositeOperator::Under ? "under" : "over", 100.0 * within, a.maxError,
                    a.countMismatches, 100.0 * mismatched,
                    static_cast<unsigned long long>(frame.lfb.fragments));
        EXPECT_GE(within, 0.999);
        EXPECT_LT(mismatched, 0.001);
        EXPECT_GT(frame.lfb.fragments, 0u);
        ++combos;
      }
    }
  }
  const double s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("  %s: %d combinations in %.1f s (CPU and GL, llvmpipe)\n", name.c_str(),
              combos, s);
}

INSTANTIATE_TEST_SUITE_P(ThesisScenes, GlBackend,
                         ::testing::Values(SceneView{"tori", "default"}, SceneView{"planes", "rev"},
                                           SceneView{"hairball", "fwd"},
                                           SceneView{"smoke", "default"},
                                           SceneView{"fence", "default"}),
                         [](const auto& param) { return param.param.scene; });

}  // namespace
}  // namespace deepimage
