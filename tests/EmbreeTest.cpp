// The Embree peer against the rasterizer's reference: on every view of the thesis scene set,
// at the size LfbSceneTest uses, at least 99.5% of pixels agree within 2/255 per channel (of
// the pixels whose coverage does not hang on the rasterizer's sub-pixel snapping, for the
// scenes of sub-pixel geometry; see snappingDominated);
// analytic quads give the exact composite; culling and the deep image match the rasterizer's;
// the CLI renders with --backend embree and refuses LFB options.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "CliRunner.h"
#include "TestScenes.h"
#include "deepimage/Composite.h"
#include "deepimage/DataPaths.h"
#include "deepimage/DepthComplexity.h"
#include "deepimage/EmbreeRenderer.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#include "deepimage/ReferenceResolve.h"
#include "deepimage/SceneLibrary.h"

namespace deepimage {
namespace {

constexpr int kW = 128;
constexpr int kH = 72;
constexpr float kTolerance = 2.0f / 255.0f;

struct Agreement {
  double fraction = 0.0;  // pixels with every channel within kTolerance
  float maxDiff = 0.0f;
  double countFraction = 0.0;   // pixels with the same number of fragments
  double stableFraction = 0.0;  // pixels whose coverage does not depend on snapping
  double stableAgreeing = 0.0;  // of those, the fraction within kTolerance
};

Agreement compare(const Image& a, const Image& b, const std::vector<uint32_t>& countsA,
                  const std::vector<uint32_t>& countsB, const std::vector<bool>* stable = nullptr) {
  Agreement r;
  size_t good = 0, sameCount = 0, stableCount = 0, stableGood = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) {
    const glm::vec4 d = glm::abs(a.pixels[i] - b.pixels[i]);
    const float m = std::max({d.r, d.g, d.b, d.a});
    r.maxDiff = std::max(r.maxDiff, m);
    good += m <= kTolerance;
    sameCount += countsA[i] == countsB[i];
    if (stable && (*stable)[i]) {
      ++stableCount;
      stableGood += m <= kTolerance;
    }
  }
  const double n = double(a.pixels.size());
  r.fraction = double(good) / n;
  r.countFraction = double(sameCount) / n;
  r.stableFraction = double(stableCount) / n;
  r.stableAgreeing = stableCount ? double(stableGood) / double(stableCount) : 1.0;
  return r;
}

// The rasterizer snaps vertices to 1/256 pixel (24.8 fixed point, like GL hardware), which
// moves triangle edges by up to about 1/360 pixel: a pixel centre that close to an edge may be
// covered by one renderer and not the other, or by the neighbouring facet. A pixel is stable
// when rays 1/128 pixel to either side of its centre, in x and in y, see as many hits as the
// centre ray and composite to within 2/255 of it.
std::vector<bool> stablePixels(const EmbreeScene& embree, const View& view,
                               const EmbreeOptions& options, const EmbreeResult& centre) {
  std::vector<bool> stable(centre.hitCounts.size(), true);
  constexpr float kProbe = 1.0f / 64.0f;
  for (glm::vec2 d :
       {glm::vec2(kProbe, 0), glm::vec2(-kProbe, 0), glm::vec2(0, kProbe), glm::vec2(0, -kProbe)}) {
    EmbreeOptions o = options;
    o.sampleOffset = glm::vec2(0.5f) + d;
    const EmbreeResult r = embree.render(view, o);
    for (size_t i = 0; i < stable.size(); ++i) {
      const glm::vec4 diff = glm::abs(r.image.pixels[i] - centre.image.pixels[i]);
      if (r.hitCounts[i] != centre.hitCounts[i] ||
          std::max({diff.r, diff.g, diff.b, diff.a}) > kTolerance)
        stable[i] = false;
    }
  }
  return stable;
}

// Scenes of thin, sub-pixel geometry at this size, where the rasterizer's snapping changes the
// coverage of many pixels (measured: 92-99.7% of pixels keep their count, and with 14
// sub-pixel bits instead of 8 every view of these scenes agrees on more than 99.6% of pixels).
// They are held to 99.5% on stable pixels, and to what snapping leaves on all pixels.
bool snappingDominated(const std::string& scene) {
  return scene == "hairball" || scene == "powerplant" || scene == "atrium";
}

class EmbreePeer : public ::testing::TestWithParam<std::string> {};

TEST_P(EmbreePeer, AgreesWithTheReference) {
  Scene scene;
  try {
    scene = makeLibraryScene(GetParam(), DataPaths::fromEnvironment());
  } catch (const FileError& e) {
    GTEST_SKIP() << "data missing: " << e.what();
  }
  RasterOptions raster;
  raster.width = kW;
  raster.height = kH;
  EmbreeOptions options;
  options.width = kW;
  options.height = kH;
  const EmbreeScene embree(scene);
  for (const View& view : scene.views) {
    SCOPED_TRACE(GetParam() + " " + view.name);
    DeepImageCapture capture;
    rasterize(scene, view, raster, capture);
    const DeepImage reference = capture.finish();
    const Image expected = referenceResolve(reference, scene.background);
    const EmbreeResult result = embree.render(view, options);
    const std::vector<bool> stable = stablePixels(embree, view, options, result);
    const Agreement a =
        compare(result.image, expected, result.hitCounts, pixelCounts(reference), &stable);
    std::printf(
        "[ embree   ] %-10s %-8s within 2/255: %7.3f%% of pixels, %7.3f%% of the %6.2f%% "
        "stable; max diff %.4f; same count %7.3f%%; hits %llu, fragments %llu\n",
        GetParam().c_str(), view.name.c_str(), 100.0 * a.fraction, 100.0 * a.stableAgreeing,
        100.0 * a.stableFraction, a.maxDiff, 100.0 * a.countFraction,
        (unsigned long long)result.stats.totalHits, (unsigned long long)reference.fragmentCount());
    EXPECT_GE(a.stableAgreeing, 0.995);
    EXPECT_GE(a.fraction, snappingDominated(GetParam()) ? 0.95 : 0.995);
  }
}

INSTANTIATE_TEST_SUITE_P(ThesisScenes, EmbreePeer,
                         ::testing::Values("grids", "planes", "tori", "hairball", "smoke", "fence",
                                           "powerplant", "atrium", "dragon", "bunny"),
                         [](const auto& param) { return param.param; });

// A w x h quad at depth z (world units; the pixel view looks down -z from z = 10), split along
// the diagonal that runs through pixel centres when the quad is square: a shared edge that
// must still cover each pixel exactly once.
void addQuad(Scene& s, float x0, float y0, float x1, float y1, float z, glm::vec4 color) {
  Mesh m;
  m.positions = {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
  m.indices = {0, 1, 2, 0, 2, 3};
  m.material = uint32_t(s.materials.size());
  s.materials.push_back(Material{"quad", color, 1.0f, -1});
  s.meshes.push_back(std::move(m));
  s.instances.push_back(Instance{uint32_t(s.meshes.size() - 1), glm::mat4(1.0f), std::nullopt});
}

EmbreeOptions unlit(int w, int h) {
  EmbreeOptions o;
  o.width = w;
  o.height = h;
  o.shading = Shading::Unlit;
  o.threads = 2;
  return o;
}

TEST(Embree, OneQuadCoversEveryPixelOnce) {
  Scene s;
  const glm::vec4 red(1.0f, 0.0f, 0.0f, 0.5f);
  addQuad(s, 0, 0, 16, 16, 0.0f, red);
  const EmbreeResult r = renderEmbree(s, test::pixelView(16, 16), unlit(16, 16));
  const glm::vec4 expected = overStep(s.background, packRgba8(red));
  for (size_t p = 0; p < r.hitCounts.size(); ++p) {
    ASSERT_EQ(r.hitCounts[p], 1u) << "pixel " << p;
    ASSERT_EQ(r.image.pixels[p], expected) << "pixel " << p;
  }
  EXPECT_EQ(r.stats.totalHits, 256u);
  EXPECT_EQ(r.stats.maxHitsPerPixel, 1u);
}

TEST(Embree, TwoOverlappingQuadsCompositeExactly) {
  Scene s;
  const glm::vec4 red(1.0f, 0.0f, 0.0f, 0.5f), blue(0.0f, 0.0f, 1.0f, 0.25f);
  addQuad(s, 0, 0, 12, 16, 0.0f, red);   // behind
  addQuad(s, 4, 0, 16, 16, 1.0f, blue);  // in front: nearer the camera at z = 10
  for (CompositeOperator op : {CompositeOperator::Over, CompositeOperator::Under}) {
    EmbreeOptions o = unlit(16, 16);
    o.op = op;
    const EmbreeResult r = renderEmbree(s, test::pixelView(16, 16), o);
    const uint32_t a = packRgba8(red), b = packRgba8(blue);
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) {
        glm::vec4 e = s.background;
        if (x < 12) e = overStep(e, a);
        if (x >= 4) e = overStep(e, b);
        const glm::vec4 got = r.image.at(x, y);
        const uint32_t n = r.hitCounts[size_t(y) * 16 + size_t(x)];
        ASSERT_EQ(n, 1u + (x >= 4 && x < 12)) << x << "," << y;
        if (op == CompositeOperator::Over) {
          ASSERT_EQ(got, e) << x << "," << y;
        } else {
          for (int c = 0; c < 4; ++c) ASSERT_NEAR(got[c], e[c], 1e-6f) << x << "," << y;
        }
      }
  }
}

TEST(Embree, NearAndFarPlanesClip) {
  Scene s;
  addQuad(s, 0, 0, 8, 8, 9.5f, glm::vec4(1.0f));    // 0.5 in front of the eye: before near
  addQuad(s, 0, 0, 8, 8, -95.0f, glm::vec4(1.0f));  // 105 away: beyond far
  addQuad(s, 0, 0, 8, 8, 0.0f, glm::vec4(1.0f));
  const EmbreeResult r = renderEmbree(s, test::pixelView(8, 8), unlit(8, 8));
  for (uint32_t n : r.hitCounts) ASSERT_EQ(n, 1u);
}

TEST(Embree, CullingMatchesTheRasterizer) {
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  const EmbreeScene embree(scene);
  for (CullMode cull : {CullMode::Back, CullMode::Front}) {
    SCOPED_TRACE(toString(cull));
    const DeepImage reference =
        test::captureAll(scene, scene.views[0], kW, kH, 0, Shading::Lit, cull);
    EmbreeOptions o;
    o.width = kW;
    o.height = kH;
    o.cull = cull;
    const EmbreeResult r = embree.render(scene.views[0], o);
    const Agreement a = compare(r.image, referenceResolve(reference, scene.background), r.hitCounts,
                                pixelCounts(reference));
    std::printf("[ embree   ] tori cull %s: pixels within 2/255 %.3f%%, same count %.3f%%\n",
                toString(cull), 100.0 * a.fraction, 100.0 * a.countFraction);
    EXPECT_GE(a.fraction, 0.995);
    EXPECT_GE(a.countFraction, 0.995);
  }
}

TEST(Embree, DeepImageHoldsEveryHitAndResolvesToTheImage) {
  const Scene scene = makeLibraryScene("grids", DataPaths::fromEnvironment());
  EmbreeOptions o;
  o.width = 40;
  o.height = 24;
  o.keepDeepImage = true;
  const EmbreeResult r = renderEmbree(scene, scene.views[0], o);
  ASSERT_TRUE(r.deep.has_value());
  EXPECT_EQ(r.deep->fragmentCount(), r.stats.totalHits);
  EXPECT_EQ(pixelCounts(*r.deep), r.hitCounts);
  EXPECT_TRUE(referenceResolve(*r.deep, scene.background).pixels == r.image.pixels);
  EXPECT_EQ(summarizeDepthComplexity(r.hitCounts).peak, r.stats.maxHitsPerPixel);
}

TEST(Embree, ResultDoesNotDependOnThreadsPacketsOrBuildQuality) {
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  EmbreeOptions o;
  o.width = 64;
  o.height = 36;
  o.threads = 1;
  const EmbreeResult one = renderEmbree(scene, scene.views[0], o);
  o.packets = false;
  const EmbreeResult single = renderEmbree(scene, scene.views[0], o);
  o.threads = 2;
  o.packets = true;
  o.buildQuality = EmbreeBuildQuality::High;  // spatial splits: duplicate hits are removed
  const EmbreeResult two = renderEmbree(scene, scene.views[0], o);
  EXPECT_TRUE(one.image.pixels == two.image.pixels);
  EXPECT_EQ(one.hitCounts, two.hitCounts);
  EXPECT_TRUE(one.image.pixels == single.image.pixels);
  EXPECT_EQ(one.hitCounts, single.hitCounts);
}

TEST(Embree, AnEmptySceneIsTheBackground) {
  Scene s;
  s.background = glm::vec4(0.25f, 0.5f, 0.75f, 1.0f);
  s.meshes.push_back(Mesh{});  // no triangles: no Embree geometry
  s.instances.push_back(Instance{});
  const EmbreeResult r = renderEmbree(s, test::pixelView(8, 4), unlit(8, 4));
  EXPECT_EQ(r.stats.totalHits, 0u);
  for (const glm::vec4& p : r.image.pixels) EXPECT_EQ(p, s.background);
}

TEST(Embree, RefusesABadSize) {
  Scene s;
  addQuad(s, 0, 0, 8, 8, 0.0f, glm::vec4(1.0f));
  EXPECT_THROW(renderEmbree(s, test::pixelView(8, 8), unlit(0, 8)), Error);
}

TEST(EmbreeCli, RendersAndRefusesLfbOptions) {
  const auto dir = test::cliTempDir("embree");
  const auto out = dir / "grids.png";
  test::CliResult r =
      test::runCli("render --backend embree --scene grids --size 64x48 -q -o " + out.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("embree: trace"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fragments:"), std::string::npos) << r.output;
  const Image image = readPng(out);
  EXPECT_EQ(image.width, 64);
  EXPECT_EQ(image.height, 48);

  for (const char* option : {"--lfb linked-lists", "--technique RBS-G", "--presort",
                             "--max-frags 8", "--layers 8", "--max-memory 1G"}) {
    r = test::runCli(std::string("render --backend embree --scene grids --size 8x8 ") + option);
    EXPECT_EQ(r.exitCode, 2) << option << ": " << r.output;
    EXPECT_NE(r.output.find("embree"), std::string::npos) << option << ": " << r.output;
  }
  r = test::runCli("render --backend nosuch --scene grids --size 8x8");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  r = test::runCli("render --scene grids --size 8x8 --bvh-quality high");  // the CPU backend
  EXPECT_EQ(r.exitCode, 2) << r.output;
  r = test::runCli("render --backend embree --scene grids --size 8x8 -q --bvh-quality high");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  r = test::runCli(
      "bench --scene grids --size 32x18 --technique BASE-IS --embree --repeat 1 --warmup 0 -q");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("| EMBREE |"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace deepimage
