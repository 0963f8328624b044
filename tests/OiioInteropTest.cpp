// Interop with a real peer: OpenImageIO's oiiotool (Debian openimageio-tools, installed by
// scripts/install-deps.sh) reads the deep files deepimage writes, deepimage reads the ones
// oiiotool writes, and both flatten them to the same image within 1/255.
#include <ImfRgbaFile.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "CliRunner.h"

namespace {

namespace fs = std::filesystem;
using deepimage::test::runCli;

bool haveOiiotool() {
  return std::system("oiiotool --version > /dev/null 2>&1") == 0;
}

int shell(const std::string& cmd) {
  return std::system((cmd + " > /dev/null 2>&1").c_str());
}

std::vector<Imf::Rgba> readFlat(const fs::path& path, int& w, int& h) {
  Imf::RgbaInputFile file(path.c_str());
  const Imath::Box2i dw = file.dataWindow();
  w = dw.max.x - dw.min.x + 1;
  h = dw.max.y - dw.min.y + 1;
  std::vector<Imf::Rgba> pixels(size_t(w) * size_t(h));
  file.setFrameBuffer(pixels.data() - dw.min.x - dw.min.y * w, 1, size_t(w));
  file.readPixels(dw.min.y, dw.max.y);
  return pixels;
}

// Largest per-channel difference between two flat RGBA EXR files of the same size.
float maxDifference(const fs::path& a, const fs::path& b) {
  int wa = 0, ha = 0, wb = 0, hb = 0;
  const auto pa = readFlat(a, wa, ha);
  const auto pb = readFlat(b, wb, hb);
  EXPECT_EQ(wa, wb);
  EXPECT_EQ(ha, hb);
  float worst = 0.0f;
  for (size_t i = 0; i < std::min(pa.size(), pb.size()); ++i)
    for (auto [x, y] :
         {std::pair{pa[i].r, pb[i].r}, {pa[i].g, pb[i].g}, {pa[i].b, pb[i].b}, {pa[i].a, pb[i].a}})
      worst = std::max(worst, std::abs(float(x) - float(y)));
  return worst;
}

class OiioInterop : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!haveOiiotool()) GTEST_SKIP() << "oiiotool not found: run scripts/install-deps.sh";
    mDir = deepimage::test::cliTempDir("oiio");
  }

  // oiiotool and deepimage each flatten the deep file; the two images agree within 1/255.
  void flattenBothAndCompare(const fs::path& deep) {
    const fs::path ours = mDir / (deep.stem().string() + "-ours.exr");
    const fs::path theirs = mDir / (deep.stem().string() + "-theirs.exr");
    ASSERT_EQ(shell("oiiotool " + deep.string() + " --flatten --ch R,G,B,A -o " + theirs.string()),
              0);
    ASSERT_EQ(
        runCli("flatten " + deep.string() + " " + ours.string() + " --background 0,0,0,0").exitCode,
        0);
    EXPECT_LE(maxDifference(ours, theirs), 1.0f / 255.0f);
  }

  fs::path mDir;
};

TEST_F(OiioInterop, OiiotoolFlattensOurDeepFileLikeWeDo) {
  const fs::path deep = mDir / "tori.exr";
  ASSERT_EQ(runCli("render --scene tori --size 96x54 -q --deep-out " + deep.string()).exitCode, 0);
  flattenBothAndCompare(deep);
}

TEST_F(OiioInterop, WeReadAndFlattenADeepFileOiiotoolWrote) {
  const fs::path deep = mDir / "deepened.exr";
  // A flat gradient with a Z channel, turned into a deep image by oiiotool. Colour stays at or
  // below alpha: deepimage keeps straight RGBA8, so emissive samples (colour > alpha) clamp.
  ASSERT_EQ(shell("oiiotool --pattern fill:top=0.1,0.2,0.3,0.4,2.0:bottom=0.5,0.4,0.1,0.8,5.0 "
                  "64x32 5 --chnames R,G,B,A,Z --deepen -o " +
                  deep.string()),
            0);
  const auto info = runCli("info " + deep.string());
  ASSERT_EQ(info.exitCode, 0) << info.output;
  EXPECT_NE(info.output.find("samples: 2048"), std::string::npos) << info.output;
  flattenBothAndCompare(deep);
}

}  // namespace
