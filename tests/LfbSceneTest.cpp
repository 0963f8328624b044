// On every view of the thesis scene set, at a small size, all five LFB layouts hold the same
// fragments as the reference capture, and every resolve technique on every layout, with one
// and two threads, over and under, gives an image bit-identical to the reference resolve.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "TestScenes.h"
#include "deepimage/Composite.h"
#include "deepimage/Error.h"
#include "deepimage/Lfb.h"
#include "deepimage/ReferenceResolve.h"
#include "deepimage/SceneLibrary.h"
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

// The scene tests skip only when a scene's data is absent; data that is present but broken
// fails them. (sceneIfDataPresent used to turn the loader's FileError into a skip.)
class TestScenesData : public ::testing::Test {
 protected:
  void SetUp() override {
    mDir = std::filesystem::path(::testing::TempDir()) /
           ("deepimage-test-scenes-" + std::to_string(getpid()));
    std::filesystem::create_directories(mDir / "cache");
    for (const char* name : {"DEEPIMAGE_DATA", "DEEPIMAGE_CACHE"})
      if (const char* v = std::getenv(name)) mSaved[name] = v;
    setenv("DEEPIMAGE_DATA", mDir.c_str(), 1);
    setenv("DEEPIMAGE_CACHE", (mDir / "cache").c_str(), 1);
  }
  void TearDown() override {
    for (const char* name : {"DEEPIMAGE_DATA", "DEEPIMAGE_CACHE"}) {
      if (mSaved.count(name))
        setenv(name, mSaved[name].c_str(), 1);
      else
        unsetenv(name);
    }
    std::filesystem::remove_all(mDir);
  }
  std::filesystem::path mDir;
  std::map<std::string, std::string> mSaved;
};

TEST_F(TestScenesData, AbsentDataIsReportedAndBrokenDataThrows) {
  std::string missing;
  EXPECT_FALSE(test::sceneIfDataPresent("bunny", missing));
  EXPECT_NE(missing.find("stanford-bunny/bunny.obj"), std::string::npos) << missing;
  std::filesystem::create_directories(mDir / "stanford-bunny");
  std::ofstream(mDir / "stanford-bunny" / "bunny.obj") << "this is not an OBJ file\nf 1 2 9\n";
  EXPECT_THROW(test::sceneIfDataPresent("bunny", missing), Error);
  // Built-in scenes need nothing.
  EXPECT_TRUE(test::sceneIfDataPresent("tori", missing));
}

TEST(TestScenes, KnowsTheDataOfEveryLibraryScene) {
  for (const SceneInfo& info : sceneLibrary()) {
    SCOPED_TRACE(info.name);
    std::vector<std::string> files;
    ASSERT_NO_THROW(files = test::dataFilesOf(info.name));
    EXPECT_EQ(files.empty(), !info.needsData);
  }
}

}  // namespace
}  // namespace deepimage
