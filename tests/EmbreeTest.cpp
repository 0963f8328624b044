// The Embree peer against the rasterizer's reference: on every view of the thesis scene set,
// at the size LfbSceneTest uses, at least 99.5% of pixels agree within 2/255 per channel (the
// README's figure; the least measured, powerplant v2, is 99.64%);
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
#include "util/ImageCompare.h"

namespace deepimage {
namespace {

constexpr int kW = 128;
constexpr int kH = 72;
constexpr float kTolerance = 2.0f / 255.0f;
constexpr double kLeastAgreement = 0.995;  // of pixels within kTolerance, on every view

struct Agreement {
  double fraction = 0.0;  // pixels with every channel within kTolerance
  float maxDiff = 0.0f;
  double countFraction = 0.0;  // pixels with the same number of fragments
};

Agreement compare(const Image& a, const Image& b, const std::vector<uint32_t>& countsA,
                  const std::vector<uint32_t>& countsB) {
  Agreement r;
  const util::PixelAgreement pa = util::pixelAgreement(a, b, kTolerance);
  size_t sameCount = 0;
  for (size_t i = 0; i < a.pixels.size(); ++i) sameCount += countsA[i] == countsB[i];
  r.fraction = pa.withinShare();
  r.maxDiff = pa.maxDifference;
  r.countFraction = double(sameCount) / double(a.pixels.size());
  return r;
}

class EmbreePeer : public ::testing::TestWithParam<std::string> {};

TEST_P(EmbreePeer, AgreesWithTheReference) {
  std::string missing;
  const std::optional<Scene> loaded = test::sceneIfDataPresent(GetParam(), missing);
  if (!loaded) GTEST_SKIP() << "data missing: " << missing;
  const Scene& scene = *loaded;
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
    // What remains are pixel centres within about 1/30000 pixel of an edge, where the
    // rasterizer's 1/16384-pixel snapping and the ray-triangle test disagree, and their hits'
    // shading (with the 1/256 snapping of GL hardware, powerplant v1 agreed on 96%).
    const Agreement a = compare(result.image, expected, result.hitCounts, pixelCounts(reference));
    std::printf(
        "[ embree   ] %-10s %-8s within 2/255: %7.3f%% of pixels; max diff %.4f; same count "
        "%7.3f%%; hits %llu, fragments %llu\n",
        GetParam().c_str(), view.name.c_str(), 100.0 * a.fraction, a.maxDiff,
        100.0 * a.countFraction, (unsigned long long)result.stats.totalHits,
        (unsigned long long)reference.fragmentCount());
    EXPECT_GE(a.fraction, kLeastAgreement);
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
    EXPECT_GE(a.fraction, kLeastAgreement);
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
  for (const char* row : {"| EMBREE static |", "| EMBREE dynamic |"})
    EXPECT_NE(r.output.find(row), std::string::npos) << row << "\n" << r.output;
}

}  // namespace
}  // namespace deepimage
