// The SIMD span shader against the scalar shader it replaces: on every view of the thesis
// scene set (at a size where spans are long, so most fragments take the SIMD path), in every
// shading mode, both give the same fragments bit for bit. Also mipLog2, which both use.
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <cmath>

#include "TestScenes.h"
#include "deepimage/DataPaths.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/ReferenceResolve.h"
#include "deepimage/SceneLibrary.h"
#include "raster/MipLog2.h"

namespace deepimage {
namespace {

DeepImage capture(const Scene& scene, const View& view, Shading shading, bool simd) {
  RasterOptions o;
  o.width = 240;
  o.height = 135;
  o.shading = shading;
  o.simdShading = simd;
  DeepImageCapture sink;
  rasterize(scene, view, o, sink);
  return sink.finish();
}

class SpanShader : public ::testing::TestWithParam<std::string> {};

TEST_P(SpanShader, MatchesTheScalarShaderBitForBit) {
  std::string missing;
  const std::optional<Scene> loaded = test::sceneIfDataPresent(GetParam(), missing);
  if (!loaded) GTEST_SKIP() << "data missing: " << missing;
  const Scene& scene = *loaded;
  for (const View& view : scene.views) {
    for (Shading shading : {Shading::Lit, Shading::Unlit, Shading::Uv, Shading::Normal}) {
      SCOPED_TRACE(GetParam() + " " + view.name + " " + toString(shading));
      const DeepImage scalar = capture(scene, view, shading, false);
      const DeepImage simd = capture(scene, view, shading, true);
      ASSERT_GT(scalar.fragmentCount(), 0u);
      ASSERT_EQ(simd.offsets(), scalar.offsets());
      size_t mismatches = 0;
      for (size_t i = 0; i < scalar.fragments().size(); ++i)
        mismatches += !(simd.fragments()[i] == scalar.fragments()[i]);
      EXPECT_EQ(mismatches, 0u) << "of " << scalar.fragments().size() << " fragments";
    }
  }
}

INSTANTIATE_TEST_SUITE_P(ThesisScenes, SpanShader,
                         ::testing::Values("grids", "planes", "tori", "hairball", "smoke", "fence",
                                           "powerplant", "atrium", "dragon", "bunny"),
                         [](const auto& param) { return param.param; });

// The same on every SIMD target this build has and this CPU runs (the test above takes the
// best one): the vector width, and on AVX-512 the conversion of the exact edge values, differ
// from target to target. Built-in scenes only (no data set needed), planes and smoke textured,
// at their first view.
TEST(SpanShader, EveryTargetMatchesTheScalarShader) {
  const std::vector<int64_t> targets = hwy::SupportedAndGeneratedTargets();
  ASSERT_FALSE(targets.empty());
  for (const char* name : {"smoke", "planes", "tori"}) {
    ASSERT_TRUE(test::dataFilesOf(name).empty()) << name << " is not built in";
    const std::optional<Scene> scene = makeLibraryScene(name, DataPaths::fromEnvironment());
    const View& view = scene->views.front();
    for (Shading shading : {Shading::Lit, Shading::Unlit, Shading::Uv, Shading::Normal}) {
      const DeepImage scalar = capture(*scene, view, shading, false);
      ASSERT_GT(scalar.fragmentCount(), 0u);
      for (int64_t target : targets) {
        SCOPED_TRACE(std::string(name) + " " + toString(shading) + " " + hwy::TargetName(target));
        hwy::SetSupportedTargetsForTest(target);
        const DeepImage simd = capture(*scene, view, shading, true);
        hwy::SetSupportedTargetsForTest(0);  // back to what the CPU supports
        ASSERT_EQ(simd.offsets(), scalar.offsets());
        ASSERT_TRUE(simd.fragments() == scalar.fragments());
      }
    }
  }
}

TEST(MipLog2, ExactAtPowersOfTwoAndCloseElsewhere) {
  for (int e = -60; e <= 60; ++e) EXPECT_EQ(raster::mipLog2(std::ldexp(1.0f, e)), float(e));
  float worst = 0.0f;
  for (float x = 1e-6f; x < 1e7f; x *= 1.0007f)
    worst = std::max(worst, std::abs(raster::mipLog2(x) - std::log2(x)));
  EXPECT_LT(worst, 4e-6f);  // a few float ulps of values up to 23
}

}  // namespace
}  // namespace deepimage
