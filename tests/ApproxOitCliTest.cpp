// Approximate OIT end to end: on a captured scene (through the linearized LFB, in arrival order)
// and through `deepimage render --technique`.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "CliRunner.h"
#include "deepimage/ApproxOit.h"
#include "deepimage/Lfb.h"
#include "deepimage/SceneLibrary.h"
#include "deepimage/Technique.h"

namespace deepimage {
namespace {

namespace fs = std::filesystem;

float largestDifference(const Image& a, const Image& b) {
  float d = 0.0f;
  for (size_t p = 0; p < a.pixels.size(); ++p)
    for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(a.pixels[p][c] - b.pixels[p][c]));
  return d;
}

// The tori at 64x48 are at most 8 deep: 8 slots hold every pixel whole.
TEST(ApproxOitCapture, EightSlotsResolveTheToriExactly) {
  const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
  RasterOptions raster;
  raster.width = 64;
  raster.height = 48;
  const auto lfb = makeLfb(LfbLayout::Linearized);
  captureLfb(*lfb, scene, scene.views.front(), raster);
  const DeepImage arrival = lfb->toDeepImage();
  ASSERT_EQ(arrival.depthComplexity().peak, 8u);
  ResolveOptions reference;
  reference.technique = parseTechnique("REFERENCE");
  const Image exact = resolveLfb(*lfb, scene.background, reference);
  const auto approx = [&](const char* name) {
    return resolveApprox(arrival, scene.background, parseApproxTechnique(name));
  };
  EXPECT_EQ(approx("KBUFFER:k=8").pixels, exact.pixels);
  EXPECT_LE(largestDifference(approx("MLAB:k=8"), exact), 1e-5f);
  EXPECT_LE(largestDifference(approx("AT:nodes=8"), exact), 1e-5f);
  EXPECT_GT(largestDifference(approx("MLAB:k=2"), exact), 1e-3f);
  EXPECT_GT(largestDifference(approx("KBUFFER:k=2"), exact), 1e-3f);
  EXPECT_GT(largestDifference(approx("WBOIT"), exact), 1e-3f);
}

std::string contents(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(ApproxOitCli, RenderWritesTheApproximationAndRefusesWhatCannotRun) {
  const fs::path dir = test::freshCliDir("ApproxOitCli", "render");
  const std::string base = "render --scene tori --size 64x48 -q ";
  auto r = test::runCli(base + "--technique KBUFFER:k=8 -o " + (dir / "k8.exr").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("KBUFFER:k=8"), std::string::npos) << r.output;
  r = test::runCli(base + "--technique REFERENCE -o " + (dir / "exact.exr").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(contents(dir / "k8.exr"), contents(dir / "exact.exr"));
  r = test::runCli(base + "--technique mlab:k=2 -o " + (dir / "mlab2.exr").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(contents(dir / "mlab2.exr"), contents(dir / "exact.exr"));

  const struct {
    std::string args;
    std::string message;
  } refused[] = {
      {"--technique MLAB:k=4 --backend gl", "runs on --backend cpu only"},
      {"--technique AT:nodes=8 --backend embree", "does not apply to --backend embree"},
      {"--technique WBOIT --lfb linked-lists", "only --lfb linearized keeps"},
      {"--technique MLAB:k=0", "k must be a whole number from 1 to 64"},
      {"--technique WBOIT:weight=eq11", "weight must be eq7, eq8, eq9 or eq10"},
      {"--technique MLAB --max-frags 4", "apply to exact techniques"},
  };
  for (const auto& c : refused) {
    const fs::path out = dir / "refused.png";
    r = test::runCli(base + c.args + " -o " + out.string());
    EXPECT_EQ(r.exitCode, 2) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.message), std::string::npos) << c.args << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
}

}  // namespace
}  // namespace deepimage
