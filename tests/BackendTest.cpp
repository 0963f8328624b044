// The backend seam (include/deepimage/Backend.h): the registry, the checks said once, and each
// backend behind the interface giving the frame its own API gives, to the bit.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "ImageExpect.h"
#include "ScopedEnv.h"
#include "deepimage/Backend.h"
#include "deepimage/DataPaths.h"
#include "deepimage/DepthComplexity.h"
#include "deepimage/EmbreeRenderer.h"
#include "deepimage/Error.h"
#include "deepimage/SceneLibrary.h"
#include "util/Statistics.h"

namespace deepimage {
namespace {

constexpr int kW = 64;
constexpr int kH = 48;

FrameOptions frameOptions(const char* technique = "BMA-RBS-L") {
  FrameOptions o;
  o.width = kW;
  o.height = kH;
  o.threads = 2;
  o.resolve.technique = parseTechnique(technique);
  return o;
}

std::string errorOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(BackendRegistry, ListsEveryBackendOnceByName) {
  ASSERT_EQ(backends().size(), size_t(BackendKind::Count));
  std::set<std::string> names;
  for (const BackendInfo& b : backends()) {
    EXPECT_TRUE(names.insert(b.name).second) << b.name;
    EXPECT_EQ(&findBackend(b.name), &backendInfo(b.kind));
    EXPECT_EQ(b.available, b.create != nullptr) << b.name;
  }
  EXPECT_EQ(names, (std::set<std::string>{"cpu", "gl", "embree"}));
  EXPECT_TRUE(backendInfo(BackendKind::Cpu).usesLfb);
  EXPECT_FALSE(backendInfo(BackendKind::Embree).usesLfb);
  const std::string message = errorOf([] { findBackend("vulkan"); });
  EXPECT_NE(message.find("'vulkan'"), std::string::npos) << message;
  EXPECT_NE(message.find("cpu, gl, embree"), std::string::npos) << message;
}

TEST(BackendChecks, SizeAndEarlyExitAreRefusedAlikeOnEveryBackend) {
  for (const BackendInfo& b : backends()) {
    if (!b.available) continue;
    SCOPED_TRACE(b.name);
    FrameOptions o = frameOptions();
    o.threads = 0;
    o.width = kMaxImageSide + 1;
    EXPECT_EQ(errorOf([&] { checkBackendOptions(b.kind, o); }),
              "image size 16385x48 is out of range (1 to 16384 per side)");
    o.width = kW;
    o.resolve.earlyExitVisibility = 0.5f;
    EXPECT_EQ(errorOf([&] { checkBackendOptions(b.kind, o); }),
              "early exit needs front-to-back compositing (under); over runs back to front");
    o.resolve.op = CompositeOperator::Under;
    EXPECT_EQ(errorOf([&] { checkBackendOptions(b.kind, o); }), "");
  }
  FrameOptions gl = frameOptions();
  EXPECT_NE(errorOf([&] { checkBackendOptions(BackendKind::Gl, gl); }).find("--threads"),
            std::string::npos);
}

TEST(CpuBackend, GivesTheFrameOfCaptureLfbAndResolveLfb) {
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  const View& view = scene.views.front();
  const std::unique_ptr<Backend> cpu = makeBackend(BackendKind::Cpu);
  for (const char* technique : {"BMA-RBS-L", "RBS-G", "BASE-IS"}) {
    SCOPED_TRACE(technique);
    const FrameOptions o = frameOptions(technique);
    Frame frame;
    cpu->capture(scene, view, o, frame);
    const DeepImage deep = cpu->readDeepImage(o);
    cpu->resolve(scene.background, o, frame);

    RasterOptions raster;
    raster.width = kW;
    raster.height = kH;
    raster.threads = 2;
    const auto lfb = makeLfb(o.layout);
    const LfbStats stats = captureLfb(*lfb, scene, view, raster);
    EXPECT_EQ(deep.fragmentCount(), lfb->toDeepImage().fragmentCount());
    EXPECT_EQ(frame.counts, pixelCounts(*lfb));
    EXPECT_EQ(frame.lfb.fragments, stats.fragments);
    ResolveOptions ro = o.resolve;
    ro.threads = 2;
    EXPECT_TRUE(test::sameImage(resolveLfb(*lfb, scene.background, ro), frame.image));
    // Stages by phase: the capture's, then the resolve's; frame times are theirs.
    ASSERT_EQ(frame.stages.size(), stats.stages.size() + frame.resolve.stages.size());
    for (size_t i = 0; i < frame.stages.size(); ++i)
      EXPECT_EQ(frame.stages[i].phase,
                i < stats.stages.size() ? StagePhase::Capture : StagePhase::Resolve);
    EXPECT_EQ(cpu->stageLabel(frame.stages.front()), "capture: " + stats.stages.front().stage);
    EXPECT_EQ(cpu->stageLabel(frame.stages.back()),
              "resolve: " + frame.resolve.stages.back().stage);
    EXPECT_GT(frame.captureMs, 0.0);
    EXPECT_DOUBLE_EQ(frame.resolveMs, frame.resolve.totalMs());
  }
}

TEST(EmbreeBackend, GivesTheFrameOfRenderEmbree) {
  if (!backendInfo(BackendKind::Embree).available) GTEST_SKIP() << "built without Embree";
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  const View& view = scene.views.front();
  FrameOptions o = frameOptions();
  o.keepDeepImage = true;
  const std::unique_ptr<Backend> embree = makeBackend(BackendKind::Embree);
  Frame frame;
  embree->capture(scene, view, o, frame);
  embree->resolve(scene.background, o, frame);
  EmbreeOptions eo;
  eo.width = kW;
  eo.height = kH;
  eo.threads = 2;
  const EmbreeResult direct = renderEmbree(scene, view, eo);
  EXPECT_TRUE(test::sameImage(direct.image, frame.image));
  EXPECT_EQ(frame.counts, direct.hitCounts);
  EXPECT_EQ(embree->readDeepImage(o).fragmentCount(), direct.stats.totalHits);
  ASSERT_TRUE(frame.embree.has_value());
  std::vector<std::string> labels;
  for (const FrameStage& s : frame.stages) labels.push_back(embree->stageLabel(s));
  EXPECT_EQ(labels, (std::vector<std::string>{"embree: build BVH", "embree: trace", "embree: shade",
                                              "embree: sort", "embree: composite"}));
  EXPECT_DOUBLE_EQ(frame.resolveMs, frame.embree->sortMs + frame.embree->compositeMs);
  EXPECT_NEAR(frame.captureMs + frame.resolveMs, frame.embree->buildMs + frame.embree->renderMs,
              1e-9);
}

TEST(GlBackend, GivesTheCpuFrameAndLeavesTransfersOutOfTheFrameTime) {
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  const View& view = scene.views.front();
  FrameOptions o = frameOptions("BASE-IS");
  o.threads = 0;
  const std::unique_ptr<Backend> gl = makeBackend(BackendKind::Gl);
  ASSERT_EQ(gl->setupStages().size(), 1u);
  EXPECT_EQ(gl->setupStages().front().name, stage::kCreateGlContext);
  EXPECT_FALSE(gl->device().empty());
  Frame frame;
  gl->capture(scene, view, o, frame);
  gl->resolve(scene.background, o, frame);

  // The exact interpolation gives the CPU's image to the bit (GlBackendTest checks more).
  FrameOptions co = o;
  co.threads = 2;
  const std::unique_ptr<Backend> cpu = makeBackend(BackendKind::Cpu);
  Frame direct;
  cpu->capture(scene, view, co, direct);
  cpu->resolve(scene.background, co, direct);
  EXPECT_TRUE(test::sameImage(direct.image, frame.image));
  EXPECT_EQ(frame.counts, direct.counts);
  double capture = 0.0, resolve = 0.0;
  bool sawTransfer = false;
  for (const FrameStage& s : frame.stages) {
    sawTransfer = sawTransfer || s.transfer;
    if (!s.transfer) (s.phase == StagePhase::Capture ? capture : resolve) += s.ms;
  }
  EXPECT_TRUE(sawTransfer) << "the geometry upload or the image read-back is a transfer";
  EXPECT_DOUBLE_EQ(frame.captureMs, capture);
  EXPECT_DOUBLE_EQ(frame.resolveMs, resolve);
}

TEST(UtilStatistics, MedianAveragesTheMiddlePairAndUpperMedianPicksOne) {
  EXPECT_EQ(util::median({}), 0.0);
  EXPECT_EQ(util::median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(util::median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_EQ(util::upperMedian({4.0, 1.0, 3.0, 2.0}), 3.0);
  EXPECT_EQ(util::upperMedian({5.0}), 5.0);
  EXPECT_EQ(util::upperMedian({}), 0.0);
}

TEST(UtilImageCompare, PixelAgreementCountsWithinTheStatedTolerance) {
  Image a(3, 1, glm::vec4(0.5f));
  Image b = a;
  b.pixels[1].g += 1.0f / 255.0f;
  b.pixels[2].a += 3.0f / 255.0f;
  const util::PixelAgreement one = util::pixelAgreement(a, b, 1.0f / 255.0f);
  EXPECT_EQ(one.pixels, 3u);
  EXPECT_EQ(one.identical, 1u);
  EXPECT_EQ(one.within, 2u);
  EXPECT_NEAR(one.maxDifference, 3.0f / 255.0f, 1e-6f);
  EXPECT_EQ(util::pixelAgreement(a, b, 0.0f).within, 1u);
  EXPECT_EQ(util::pixelAgreement(a, Image(2, 1), 1.0f).pixels, 0u);
}

TEST(UtilImageCompare, AFailedComparisonLeavesItsImagesWhereTheEnvironmentSays) {
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / "deepimage-backend-test-images";
  std::filesystem::remove_all(folder);
  Image a(4, 2, glm::vec4(0.25f));
  Image b = a;
  b.pixels[3] = glm::vec4(1.0f);
  {
    test::ScopedEnv env("DEEPIMAGE_TEST_IMAGES", folder.string().c_str());
    const ::testing::AssertionResult r = test::sameImage(a, b, "tile");
    EXPECT_FALSE(r);
    EXPECT_NE(std::string(r.message()).find("1 of 8 pixels differ"), std::string::npos)
        << r.message();
    EXPECT_TRUE(test::sameImage(a, a));
  }
  for (const char* suffix : {"expected.exr", "actual.exr", "diff.png"})
    EXPECT_TRUE(std::filesystem::exists(
        folder / ("UtilImageCompare.AFailedComparisonLeavesItsImagesWhereTheEnvironmentSays.tile." +
                  std::string(suffix))))
        << suffix;
  {
    test::ScopedEnv env("DEEPIMAGE_TEST_IMAGES", nullptr);
    EXPECT_TRUE(util::failureImageFolder().empty());
  }
  std::filesystem::remove_all(folder);
}

}  // namespace
}  // namespace deepimage
