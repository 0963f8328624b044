// On every view of the thesis scene set, at a small size, all five LFB layouts hold the same
// fragments as the reference capture, and every resolve technique on every layout, with one
// and two threads, gives an image bit-identical to the reference resolve.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>

#include "TestScenes.h"
#include "deepimage/Lfb.h"
#include "deepimage/ReferenceResolve.h"
#include "deepimage/Technique.h"

namespace deepimage {
namespace {

constexpr int kW = 128;
constexpr int kH = 72;

class LfbScene : public ::testing::TestWithParam<std::string> {};

TEST_P(LfbScene, AllLayoutsAndTechniquesMatchTheReference) {
  std::string missing;
  const std::optional<Scene> loaded = test::sceneIfDataPresent(GetParam(), missing);
  if (!loaded) GTEST_SKIP() << "data missing: " << missing;
  const Scene& scene = *loaded;
  RasterOptions raster;
  raster.width = kW;
  raster.height = kH;
  for (const View& view : scene.views) {
    SCOPED_TRACE(GetParam() + " " + view.name);
    DeepImageCapture capture;
    rasterize(scene, view, raster, capture);
    DeepImage reference = capture.finish();
    const Image expected = referenceResolve(reference, scene.background);
    reference.sortPixels();
    ASSERT_GT(reference.fragmentCount(), 0u);
    for (LfbLayout layout : kAllLfbLayouts) {
      SCOPED_TRACE(toString(layout));
      LfbOptions options;
      options.bruteForceLayers = std::max(1u, reference.depthComplexity().peak);
      options.predictedFragments = 100;  // linked layouts grow and re-render
      const auto lfb = makeLfb(layout, options);
      const LfbStats stats = captureLfb(*lfb, scene, view, raster);
      EXPECT_EQ(stats.droppedFragments, 0u);
      DeepImage deep = lfb->toDeepImage();
      const Image image = referenceResolve(deep, scene.background);
      deep.sortPixels();
      ASSERT_EQ(deep.offsets(), reference.offsets());
      ASSERT_TRUE(deep.fragments() == reference.fragments());
      ASSERT_TRUE(image.pixels == expected.pixels);

      int run = 0;
      for (const Technique& t : test::exactTechniques()) {
        SCOPED_TRACE(t.name());
        ResolveOptions ro;
        ro.technique = t;
        ro.threads = 1 + run++ % 2;
        if (t.sort == SortKind::RegisterBlockGlobal) {
          captureLfb(*lfb, scene, view, raster);  // it sorts in place: start from a capture
        }
        ResolveStats rs;
        const Image resolved = resolveLfb(*lfb, scene.background, ro, &rs);
        ASSERT_TRUE(resolved.pixels == expected.pixels);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(ThesisScenes, LfbScene,
                         ::testing::Values("grids", "planes", "tori", "hairball", "smoke", "fence",
                                           "powerplant", "atrium", "dragon", "bunny"),
                         [](const auto& param) { return param.param; });

}  // namespace
}  // namespace deepimage
