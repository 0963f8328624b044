// Interop with a real peer: OpenImageIO's oiiotool (Debian openimageio-tools, installed by
// scripts/install-deps.sh) reads the deep files deepimage writes, deepimage reads the ones
// oiiotool writes, and both flatten them to the same image within 1/255; deep merges of offset
// layers agree with oiiotool's --deepmerge, and every output keeps the inputs' windows.
#include <ImfRgbaFile.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "CliRunner.h"
#include "DeepExrFiles.h"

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

// What oiiotool says a file's windows are: "minx, miny, maxx, maxy / ..." (data / display).
std::string oiioWindows(const fs::path& path) {
  const std::string cmd =
      "oiiotool " + path.string() + " --echo '{TOP.datawindow} / {TOP.displaywindow}' 2>&1";
  std::string out;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return out;
  std::array<char, 512> buf;
  while (fgets(buf.data(), int(buf.size()), pipe)) out += buf.data();
  pclose(pipe);
  while (!out.empty() && (out.back() == '\n' || out.back() == ' ')) out.pop_back();
  return out;
}

struct FlatFile {
  Imath::Box2i dataWindow;
  int width = 0;
  std::vector<Imf::Rgba> pixels;
  // Colour at (x, y) in display coordinates; nothing (0) outside the data window.
  Imf::Rgba at(int x, int y) const {
    if (x < dataWindow.min.x || x > dataWindow.max.x || y < dataWindow.min.y ||
        y > dataWindow.max.y)
      return Imf::Rgba(0, 0, 0, 0);
    return pixels[size_t(y - dataWindow.min.y) * size_t(width) + size_t(x - dataWindow.min.x)];
  }
};

FlatFile readFlatWindowed(const fs::path& path) {
  FlatFile f;
  int h = 0;
  f.pixels = readFlat(path, f.width, h);
  f.dataWindow = Imf::RgbaInputFile(path.c_str()).dataWindow();
  return f;
}

// The share of pixels of window where a and b agree within tolerance in every channel.
double agreement(const FlatFile& a, const FlatFile& b, const Imath::Box2i& window, float tolerance,
                 float* worst = nullptr) {
  uint64_t good = 0, all = 0;
  float most = 0.0f;
  for (int y = window.min.y; y <= window.max.y; ++y)
    for (int x = window.min.x; x <= window.max.x; ++x) {
      const Imf::Rgba p = a.at(x, y), q = b.at(x, y);
      const float d =
          std::max({std::abs(float(p.r) - float(q.r)), std::abs(float(p.g) - float(q.g)),
                    std::abs(float(p.b) - float(q.b)), std::abs(float(p.a) - float(q.a))});
      most = std::max(most, d);
      good += d <= tolerance;
      ++all;
    }
  if (worst) *worst = most;
  return all ? double(good) / double(all) : 1.0;
}

Imath::Box2i box(int x0, int y0, int x1, int y1) {
  return Imath::Box2i(Imath::V2i(x0, y0), Imath::V2i(x1, y1));
}

// Three layers of a shot, offset and overlapping only in part, half HDR colour, point samples
// as renderers write them: deepimage's merge then flatten against oiiotool's --deepmerge then
// --flatten. (With volumes the two part where a point sample of one file starts a split piece
// of another's volume: oiiotool 2.4 sorts by Z alone and may put the volume piece in front;
// deepimage sorts by Z then ZBack, the point first. DeepExrMerge tests cover volumes.)
TEST_F(OiioInterop, MergeOfOffsetLayersFlattensLikeOiiotoolDeepmerge) {
  const Imath::Box2i display = box(0, 0, 63, 47);
  const fs::path l1 = mDir / "layer1.exr", l2 = mDir / "layer2.exr", l3 = mDir / "layer3.exr";
  using deepimage::test::randomLayer;
  deepimage::test::writeLayer(l1, randomLayer(box(0, 0, 47, 31), display, 11, 0.7, 0.0f));
  deepimage::test::writeLayer(l2, randomLayer(box(20, 10, 63, 47), display, 12, 0.7, 0.0f));
  deepimage::test::writeLayer(l3, randomLayer(box(-8, 30, 30, 55), display, 13, 0.7, 0.0f));
  const fs::path merged = mDir / "merged.exr", ours = mDir / "merged-flat.exr";
  const fs::path theirs = mDir / "oiio-merged-flat.exr";
  const auto m = runCli("merge " + l1.string() + " " + l2.string() + " " + l3.string() + " -q -o " +
                        merged.string());
  ASSERT_EQ(m.exitCode, 0) << m.output;
  ASSERT_EQ(runCli("flatten -q " + merged.string() + " " + ours.string()).exitCode, 0);
  ASSERT_EQ(shell("oiiotool " + l1.string() + " " + l2.string() + " --deepmerge " + l3.string() +
                  " --deepmerge --flatten --ch R,G,B,A -o " + theirs.string()),
            0);
  // The union of the data windows, in the union of the display windows, as oiiotool has it.
  const std::string windows = "-8, 0, 63, 55 / 0, 0, 63, 47";
  EXPECT_EQ(oiioWindows(merged), windows);
  EXPECT_EQ(oiioWindows(ours), windows);
  EXPECT_EQ(oiioWindows(theirs), windows);
  float worst = 0.0f;
  const double share = agreement(readFlatWindowed(ours), readFlatWindowed(theirs),
                                 box(-8, 0, 63, 55), 2.0f / 255.0f, &worst);
  EXPECT_GE(share, 0.9999) << "worst difference " << worst;
  // oiiotool flattens our merged file the same way.
  const fs::path theirsOfOurs = mDir / "oiio-flat-of-ours.exr";
  ASSERT_EQ(
      shell("oiiotool " + merged.string() + " --flatten --ch R,G,B,A -o " + theirsOfOurs.string()),
      0);
  EXPECT_GE(agreement(readFlatWindowed(ours), readFlatWindowed(theirsOfOurs), box(-8, 0, 63, 55),
                      2.0f / 255.0f),
            0.9999);
}

TEST_F(OiioInterop, OiiotoolSeesTheInputsWindowsInOurOutputs) {
  const fs::path layer = mDir / "windowed.exr";
  deepimage::test::writeLayer(
      layer, deepimage::test::randomLayer(box(5, 9, 40, 30), box(0, 0, 47, 35), 21));
  ASSERT_EQ(oiioWindows(layer), "5, 9, 40, 30 / 0, 0, 47, 35");
  const fs::path flat = mDir / "windowed-flat.exr", merged = mDir / "windowed-merged.exr";
  ASSERT_EQ(runCli("flatten -q " + layer.string() + " " + flat.string()).exitCode, 0);
  ASSERT_EQ(runCli("merge -q " + layer.string() + " -o " + merged.string()).exitCode, 0);
  EXPECT_EQ(oiioWindows(flat), oiioWindows(layer));
  EXPECT_EQ(oiioWindows(merged), oiioWindows(layer));
}

}  // namespace
