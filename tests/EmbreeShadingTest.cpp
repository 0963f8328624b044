// The Embree peer's SIMD shading (hits gathered by material, interpolated and shaded a vector
// at a time) against its scalar path (FragmentShader, a hit at a time): the same image and the
// same fragments, bit for bit, in every shading mode, textured and untextured, on every SIMD
// target this build has. Every fragment is compared, so one lane shaded differently fails.
// Also the constant (visibility-only) shading on both the peer and the rasterizer.
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <algorithm>
#include <glm/gtc/matrix_transform.hpp>
#include <string>

#include "CliRunner.h"
#include "TestScenes.h"
#include "deepimage/DataPaths.h"
#include "deepimage/EmbreeRenderer.h"
#include "deepimage/Error.h"
#include "deepimage/Fragment.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/ReferenceResolve.h"
#include "deepimage/SceneLibrary.h"
#include "deepimage/Srgb.h"

namespace deepimage {
namespace {

constexpr Shading kModes[] = {Shading::Lit, Shading::Unlit, Shading::Uv, Shading::Normal,
                              Shading::Constant};

EmbreeResult peer(const EmbreeScene& embree, const View& view, Shading shading, bool simd,
                  int width = 160, int height = 90) {
  EmbreeOptions o;
  o.width = width;
  o.height = height;
  o.shading = shading;
  o.simdShading = simd;
  o.keepDeepImage = true;
  return embree.render(view, o);
}

// The count of fragments that differ (0 when the images and fragment lists are the same).
size_t mismatches(const EmbreeResult& a, const EmbreeResult& b) {
  EXPECT_EQ(a.deep->offsets(), b.deep->offsets());
  if (a.deep->offsets() != b.deep->offsets()) return a.deep->fragments().size();
  size_t bad = 0;
  for (size_t i = 0; i < a.deep->fragments().size(); ++i)
    bad += !(a.deep->fragments()[i] == b.deep->fragments()[i]);
  for (size_t i = 0; i < a.image.pixels.size(); ++i) bad += a.image.pixels[i] != b.image.pixels[i];
  return bad;
}

bool textured(const Scene& scene) {
  for (const Material& m : scene.materials)
    if (m.diffuseTexture >= 0) return true;
  return false;
}

// Built-in scenes (no data set): smoke and planes textured, tori and grids not; every target.
TEST(EmbreeShading, SimdMatchesScalarOnEveryTarget) {
  const std::vector<int64_t> targets = hwy::SupportedAndGeneratedTargets();
  ASSERT_FALSE(targets.empty());
  bool sawTextured = false, sawUntextured = false;
  for (const char* name : {"smoke", "planes", "tori", "grids"}) {
    ASSERT_TRUE(test::dataFilesOf(name).empty()) << name << " is not built in";
    const std::optional<Scene> scene = makeLibraryScene(name, DataPaths::fromEnvironment());
    (textured(*scene) ? sawTextured : sawUntextured) = true;
    const EmbreeScene embree(*scene);
    const View& view = scene->views.front();
    for (Shading shading : kModes) {
      const EmbreeResult scalar = peer(embree, view, shading, false);
      ASSERT_GT(scalar.stats.shadedHits, 1000u) << name;
      for (int64_t target : targets) {
        SCOPED_TRACE(std::string(name) + " " + toString(shading) + " " + hwy::TargetName(target));
        hwy::SetSupportedTargetsForTest(target);
        const EmbreeResult simd = peer(embree, view, shading, true);
        hwy::SetSupportedTargetsForTest(0);  // back to what the CPU supports
        EXPECT_EQ(simd.stats.shadedHits, scalar.stats.shadedHits);
        EXPECT_EQ(mismatches(simd, scalar), 0u) << "of " << scalar.deep->fragmentCount();
      }
    }
  }
  EXPECT_TRUE(sawTextured);
  EXPECT_TRUE(sawUntextured);
}

// The thesis scenes with real meshes (textured atrium and power plant among them), every view,
// at the best target.
class EmbreeShadingScene : public ::testing::TestWithParam<std::string> {};

TEST_P(EmbreeShadingScene, SimdMatchesScalarBitForBit) {
  std::string missing;
  const std::optional<Scene> loaded = test::sceneIfDataPresent(GetParam(), missing);
  if (!loaded) GTEST_SKIP() << "data missing: " << missing;
  const EmbreeScene embree(*loaded);
  for (const View& view : loaded->views) {
    for (Shading shading : {Shading::Lit, Shading::Unlit}) {
      SCOPED_TRACE(GetParam() + " " + view.name + " " + toString(shading));
      const EmbreeResult scalar = peer(embree, view, shading, false, 128, 72);
      const EmbreeResult simd = peer(embree, view, shading, true, 128, 72);
      ASSERT_GT(scalar.deep->fragmentCount(), 0u);
      EXPECT_EQ(mismatches(simd, scalar), 0u) << "of " << scalar.deep->fragmentCount();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(ThesisScenes, EmbreeShadingScene,
                         ::testing::Values("atrium", "powerplant", "fence"),
                         [](const auto& param) { return param.param; });

// Constant shading: each fragment is its material's colour and alpha, untextured and unlit, on
// the peer and on the rasterizer alike (visibility only: the same fragments as any shading).
TEST(EmbreeShading, ConstantIsTheMaterialColourOnBothBackends) {
  const std::optional<Scene> scene = makeLibraryScene("planes", DataPaths::fromEnvironment());
  ASSERT_TRUE(textured(*scene));
  const View& view = scene->views.front();
  const EmbreeScene embree(*scene);
  const EmbreeResult lit = peer(embree, view, Shading::Lit, true);
  const EmbreeResult constant = peer(embree, view, Shading::Constant, true);
  ASSERT_EQ(constant.deep->offsets(), lit.deep->offsets());
  std::vector<uint32_t> colours;
  for (const Material& m : scene->materials)
    colours.push_back(packSrgb8Alpha8(
        glm::vec4(srgbToLinear(glm::vec3(m.baseColor)), m.baseColor.a * m.opacity)));
  size_t differentFromLit = 0;
  for (size_t i = 0; i < constant.deep->fragments().size(); ++i) {
    const Fragment f = constant.deep->fragments()[i];
    EXPECT_NE(std::find(colours.begin(), colours.end(), f.rgba), colours.end()) << i;
    EXPECT_EQ(f.depth, lit.deep->fragments()[i].depth);
    differentFromLit += f.rgba != lit.deep->fragments()[i].rgba;
  }
  EXPECT_GT(differentFromLit, 0u);  // lit shading changes colours: constant did not light
  // The rasterizer, SIMD and scalar, gives each fragment one of the same colours.
  for (bool simd : {true, false}) {
    RasterOptions o;
    o.width = 160;
    o.height = 90;
    o.shading = Shading::Constant;
    o.simdShading = simd;
    DeepImageCapture sink;
    rasterize(*scene, view, o, sink);
    const DeepImage raster = sink.finish();
    ASSERT_GT(raster.fragmentCount(), 0u);
    for (const Fragment& f : raster.fragments())
      ASSERT_NE(std::find(colours.begin(), colours.end(), f.rgba), colours.end());
  }
}

// The per-fragment shading figures `render --stats` prints: the rasterizer times the SIMD
// shading of every fragment of its shading pass (only when asked), the peer counts every hit it
// shaded (at least those it kept).
TEST(EmbreeShading, ShadingTimesCountEveryFragment) {
  const std::optional<Scene> scene = makeLibraryScene("planes", DataPaths::fromEnvironment());
  const View& view = scene->views.front();
  for (bool timed : {false, true}) {
    RasterOptions o;
    o.width = 160;
    o.height = 90;
    o.timeShading = timed;
    DeepImageCapture sink;
    const RasterStats stats = rasterize(*scene, view, o, sink);
    const DeepImage deep = sink.finish();
    ASSERT_GT(deep.fragmentCount(), 0u);
    EXPECT_EQ(stats.shadedFragments, timed ? deep.fragmentCount() : 0u);
    EXPECT_EQ(stats.shadeThreadMs > 0.0, timed);
  }
  const EmbreeScene embree(*scene);
  const EmbreeResult r = peer(embree, view, Shading::Lit, true);
  EXPECT_GE(r.stats.shadedHits, r.stats.totalHits);
  EXPECT_EQ(r.stats.totalHits, r.deep->fragmentCount());
  EXPECT_GT(r.stats.shadeMs, 0.0);
}

// A dynamic scene: rebuild() takes the instances where they are now, as a fresh EmbreeScene
// would; without it the BVH stays where it was built (static).
TEST(EmbreeDynamic, RebuildFollowsMovedInstances) {
  std::optional<Scene> scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  ASSERT_GE(scene->instances.size(), 2u);
  const View view = scene->views.front();
  EmbreeScene embree(*scene);
  const EmbreeResult before = peer(embree, view, Shading::Lit, true);
  EXPECT_GT(embree.buildMs(), 0.0);
  scene->instances[0].transform =
      glm::translate(scene->instances[0].transform, glm::vec3(0.3f, -0.2f, 0.1f));
  scene->instances[1].transform = glm::scale(scene->instances[1].transform, glm::vec3(1.2f));
  const EmbreeResult stale = peer(embree, view, Shading::Lit, true);
  EXPECT_EQ(mismatches(stale, before), 0u);  // static: the BVH (and normals) as built
  const double ms = embree.rebuild();
  EXPECT_GT(ms, 0.0);
  EXPECT_EQ(embree.buildMs(), ms);
  const EmbreeResult moved = peer(embree, view, Shading::Lit, true);
  const EmbreeScene fresh(*scene);
  const EmbreeResult expected = peer(fresh, view, Shading::Lit, true);
  EXPECT_EQ(mismatches(moved, expected), 0u);
  EXPECT_NE(moved.image.pixels, before.image.pixels);
  scene->meshes[scene->instances[0].mesh].positions.pop_back();
  EXPECT_THROW(embree.rebuild(), Error);
}

TEST(EmbreeShadingCli, StatsReportShadingPerFragmentOnBothBackends) {
  test::CliResult r =
      test::runCli("render --backend embree --scene planes --size 64x48 -q --stats");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("ns per hit"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("static scene (BVH built once, apart)"), std::string::npos) << r.output;
  r = test::runCli("render --scene planes --size 64x48 -q --stats");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("ns per fragment"), std::string::npos) << r.output;
  for (const char* backend : {"cpu", "embree"}) {
    r = test::runCli(std::string("render --backend ") + backend +
                     " --scene planes --size 32x24 -q --shading constant");
    EXPECT_EQ(r.exitCode, 0) << backend << ": " << r.output;
  }
}

}  // namespace
}  // namespace deepimage
