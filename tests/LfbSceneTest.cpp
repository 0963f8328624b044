// On every view of the thesis scene set, at a small size, all five LFB layouts hold the same
// fragments as the reference capture, and every resolve technique on every layout, with one
// and two threads, over and under, gives an image bit-identical to the reference resolve.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <memory>

#include "TestScenes.h"
#include "deepimage/Composite.h"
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
    reference.sortPixels();
    ASSERT_GT(reference.fragmentCount(), 0u);
    // The expected images, from the reference capture: the reference resolve for over, and
    // its sorted lists composited front to back for under.
    std::map<CompositeOperator, Image> expected;
    expected[CompositeOperator::Over] = referenceResolve(reference, scene.background);
    Image& under = expected[CompositeOperator::Under] = Image(kW, kH);
    for (size_t p = 0; p < reference.pixelCount(); ++p)
      under.pixels[p] = compositeUnder(reference.pixel(p), scene.background);
    for (LfbLayout layout : kAllLfbLayouts) {
      SCOPED_TRACE(toString(layout));
      LfbOptions options;
      options.bruteForceLayers = std::max(1u, reference.depthComplexity().peak);
      options.predictedFragments = 100;  // linked layouts grow and re-render
      const auto lfb = makeLfb(layout, options);
      const LfbStats stats = captureLfb(*lfb, scene, view, raster);
      EXPECT_EQ(stats.droppedFragments, 0u);
      DeepImage deep = lfb->toDeepImage();
      deep.sortPixels();
      ASSERT_EQ(deep.offsets(), reference.offsets());
      ASSERT_TRUE(deep.fragments() == reference.fragments());

      for (const Technique& t : test::exactTechniques())
        for (CompositeOperator op : {CompositeOperator::Over, CompositeOperator::Under})
          for (int threads : {1, 2}) {
            SCOPED_TRACE(t.name() + (op == CompositeOperator::Over ? " over " : " under ") +
                         std::to_string(threads) + " threads");
            ResolveOptions ro;
            ro.technique = t;
            ro.op = op;
            ro.threads = threads;
            if (t.sort == SortKind::RegisterBlockGlobal) {
              captureLfb(*lfb, scene, view, raster);  // it sorts in place: start from a capture
            }
            const Image resolved = resolveLfb(*lfb, scene.background, ro);
            ASSERT_TRUE(resolved.pixels == expected[op].pixels);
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
