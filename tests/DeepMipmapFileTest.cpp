// A deep mipmap as a file (docs/MIPMAP.md): every level one part of a multi-part deep EXR,
// read back level by level with its normals and camera; the baselines (discard, regular) in
// the same form; `deepimage mipmap`, `info`, `flatten --level` and `reproject --level`; what
// oiiotool sees; and bad input refused with exit 2, one line naming the file, nothing written.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "CliRunner.h"
#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#include "deepimage/Octahedral.h"
#include "deepimage/SceneLibrary.h"
#include "mipmap/MipmapCapture.h"
#include "mipmap/MipmapFile.h"
#include "mipmap/RegularMipmap.h"

namespace deepimage::mipmap {
namespace {

namespace fs = std::filesystem;

// The tori at 24x20 (odd sizes on the way down: 12x10, 6x5, 3x3, 2x2, 1x1).
struct Tori {
  sampling::GeometricCapture capture;
  std::vector<uint32_t> normals;
};
const Tori& tori() {
  static const Tori t = [] {
    const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
    Tori r{captureForMipmap(scene, orthographicFraming(scene), 24, 20), {}};
    for (const auto& g : r.capture.geometry) r.normals.push_back(g.normal);
    return r;
  }();
  return t;
}

TEST(DeepMipmapFile, EveryLevelReadsBackWithItsNormalsCameraAndTags) {
  const Tori& t = tori();
  const fs::path dir = test::freshCliDir("DeepMipmapFile", "roundtrip");
  for (MipmapMethod method : {MipmapMethod::TwoD, MipmapMethod::ThreeD, MipmapMethod::Discard}) {
    const std::vector<MipmapFileLevel> levels =
        mipmapFileLevels(t.capture.image, t.normals, t.capture.view, method);
    ASSERT_EQ(levels.size(), 6u);  // 24x20 .. 1x1
    const fs::path path = dir / (std::string(mipmapMethodName(method)) + ".exr");
    writeMipmapExr(path, levels, method);
    for (size_t i = 0; i < levels.size(); ++i) {
      DeepReadReport report;
      DeepReadOptions read;
      read.part = int(i);
      std::vector<uint32_t> normals;
      const DeepImage got = readDeepExr(path, normals, &report, read);
      const DeepImage& want = levels[i].image;
      EXPECT_EQ(report.parts, 6);
      EXPECT_EQ(report.mipmapLevel, int(i));
      EXPECT_EQ(report.mipmapMethod, mipmapMethodName(method));
      EXPECT_EQ(report.partName, "level" + std::to_string(i));
      ASSERT_EQ(got.width(), want.width());
      ASSERT_EQ(got.height(), want.height());
      ASSERT_EQ(got.offsets(), want.offsets()) << "level " << i;
      ASSERT_EQ(normals.size(), levels[i].normals.size());
      for (size_t f = 0; f < got.fragmentCount(); ++f) {
        EXPECT_EQ(got.fragments()[f].rgba, want.fragments()[f].rgba);
        EXPECT_EQ(got.fragments()[f].depth, want.fragments()[f].depth);
        EXPECT_GT(glm::dot(decodeOctahedral(normals[f]), decodeOctahedral(levels[i].normals[f])),
                  0.99999f);
      }
      // The level's camera: halfCamera's pixels, so the raycaster places them as built.
      ASSERT_TRUE(report.camera);
      if (i > 0) {
        const sampling::CaptureCamera below = sampling::CaptureCamera::from(
            *levels[i - 1].camera, levels[i - 1].image.width(), levels[i - 1].image.height());
        const sampling::CaptureCamera here =
            sampling::CaptureCamera::from(*report.camera, got.width(), got.height());
        EXPECT_FLOAT_EQ(here.orthoHeight, halfCamera(below).orthoHeight) << "level " << i;
      }
    }
    DeepReadOptions past;
    past.part = 6;
    try {
      readDeepExrCounts(
          path, [](int, std::span<const uint32_t>) {}, nullptr, past);
      ADD_FAILURE() << "level 6 read";
    } catch (const FileError& e) {
      EXPECT_NE(std::string(e.what()).find("has no level 6 (its levels are 0 to 5)"),
                std::string::npos)
          << e.what();
    }
  }
}

// writeDeepExrParts on its own: parts of different sizes share the first's display window,
// each reads back whole; a file of parts that is no mipmap says "part" and notes what it read.
TEST(DeepMipmapFile, PartsOfAnyFileReadBackOneByOne) {
  const fs::path dir = test::freshCliDir("DeepMipmapFile", "parts");
  const DeepImage a(3, 2, {0, 1, 1, 2, 2, 2, 3},
                    {{0xff0000ffu, 1.0f}, {0x8000ff00u, 2.0f}, {0xffffffffu, 3.0f}});
  const DeepImage b(1, 1, {0, 1}, {{0xff00ff00u, 0.5f}});
  const DeepExrPart parts[2] = {{"first", &a, {}, -1, ""}, {"second", &b, {}, -1, ""}};
  const fs::path path = dir / "two.exr";
  writeDeepExrParts(path, parts);
  DeepReadReport r0, r1;
  const DeepImage got0 = readDeepExr(path, &r0);
  DeepReadOptions second;
  second.part = 1;
  const DeepImage got1 = readDeepExr(path, &r1, second);
  EXPECT_EQ(r0.parts, 2);
  EXPECT_EQ(r0.partName, "first");
  EXPECT_EQ(r1.partName, "second");
  EXPECT_FALSE(r1.mipmapLevel);
  EXPECT_EQ(got0.fragmentCount(), 3u);
  EXPECT_EQ(got0.offsets(), a.offsets());
  ASSERT_EQ(got1.fragmentCount(), 1u);
  EXPECT_EQ(got1.fragments()[0].depth, 0.5f);
  EXPECT_EQ(r1.dataWindow.width(), 1);
  EXPECT_EQ(r1.displayWindow.width(), 3);  // OpenEXR: the first part's
  ASSERT_EQ(r0.notes.size(), 1u);
  EXPECT_EQ(r0.notes[0], "the file has 2 parts; only part 0 was read");
  DeepReadOptions third;
  third.part = 2;
  try {
    readDeepExr(path, nullptr, third);
    ADD_FAILURE() << "part 2 read";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("has no part 2 (its parts are 0 to 1)"), std::string::npos)
        << e.what();
  }
  const DeepExrPart same[2] = {{"x", &a, {}, -1, ""}, {"x", &b, {}, -1, ""}};
  EXPECT_THROW(writeDeepExrParts(dir / "same.exr", same), Error);
  EXPECT_FALSE(fs::exists(dir / "same.exr"));
}

TEST(DeepMipmapFile, DiscardKeepsEachTilesTopLeftPixel) {
  const Tori& t = tori();
  const auto levels =
      mipmapFileLevels(t.capture.image, t.normals, t.capture.view, MipmapMethod::Discard);
  for (size_t l = 1; l < levels.size(); ++l) {
    const DeepImage& below = levels[l - 1].image;
    const DeepImage& here = levels[l].image;
    for (int y = 0; y < here.height(); ++y)
      for (int x = 0; x < here.width(); ++x) {
        const size_t p = size_t(y) * size_t(here.width()) + size_t(x);
        const size_t q = size_t(2 * y) * size_t(below.width()) + size_t(2 * x);
        ASSERT_EQ(here.count(p), below.count(q));
        for (size_t k = 0; k < here.count(p); ++k) {
          EXPECT_EQ(here.fragments()[here.offsets()[p] + k].key(),
                    below.fragments()[below.offsets()[q] + k].key());
          EXPECT_EQ(levels[l].normals[here.offsets()[p] + k],
                    levels[l - 1].normals[below.offsets()[q] + k]);
        }
      }
  }
}

TEST(DeepMipmapFile, RegularLevelsCompositeToTheRegularMipmapAtTheFrontDepth) {
  const Tori& t = tori();
  const auto levels = mipmapFileLevels(t.capture.image, {}, std::nullopt, MipmapMethod::Regular);
  const std::vector<Image> regular = regularMipmap(compositeSorted(t.capture.image));
  ASSERT_EQ(levels.size(), regular.size() + 1);
  EXPECT_TRUE(levels[1].normals.empty());
  for (size_t l = 1; l < levels.size(); ++l) {
    const Image flat = compositeSorted(levels[l].image);
    for (size_t p = 0; p < flat.pixels.size(); ++p) {
      const glm::vec4 d = glm::abs(flat.pixels[p] - regular[l - 1].pixels[p]);
      ASSERT_LE(std::max(std::max(d.r, d.g), std::max(d.b, d.a)), 0.01f) << l << " " << p;
      ASSERT_LE(levels[l].image.count(p), 1u);
    }
  }
  // Level 1's fragment sits at the nearest depth of its tile.
  const DeepImage& in = levels[0].image;
  for (int y = 0; y < levels[1].image.height(); ++y)
    for (int x = 0; x < levels[1].image.width(); ++x) {
      float front = 1e30f;
      for (int k = 0; k < 4; ++k) {
        const size_t q = size_t(2 * y + k / 2) * size_t(in.width()) + size_t(2 * x + k % 2);
        for (const Fragment& f : in.pixel(q)) front = std::min(front, f.depth);
      }
      const auto px =
          levels[1].image.pixel(size_t(y) * size_t(levels[1].image.width()) + size_t(x));
      if (!px.empty()) {
        EXPECT_EQ(px[0].depth, front);
      }
    }
}

TEST(DeepMipmapFile, DeepMethodsNeedNormalsAndACamera) {
  const Tori& t = tori();
  EXPECT_THROW(mipmapFileLevels(t.capture.image, {}, t.capture.view, MipmapMethod::TwoD), Error);
  EXPECT_THROW(mipmapFileLevels(t.capture.image, t.normals, std::nullopt, MipmapMethod::Discard),
               Error);
}

bool haveOiiotool() {
  return std::system("oiiotool --version > /dev/null 2>&1") == 0;
}

TEST(DeepMipmapFile, TheCliWritesLevelsThatInfoFlattenReprojectAndOiiotoolRead) {
  const fs::path dir = test::freshCliDir("DeepMipmapFile", "cli");
  const std::string exr = (dir / "tori.exr").string(), mip = (dir / "mip.exr").string();
  auto r = test::runCli("render --scene tori --size 40x32 -q -o " + (dir / "t.png").string() +
                        " --deep-out " + exr);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  r = test::runCli("mipmap " + exr + " --mode 3d -o " + mip);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("level 5: 2x1"), std::string::npos) << r.output;
  r = test::runCli("info -q " + mip);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("levels: 7 (mipmap 3d, one part each)"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("level 2 \"level2\": 10x8"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("level 6 \"level6\": 1x1"), std::string::npos) << r.output;
  r = test::runCli("flatten -q --level 2 " + mip + " " + (dir / "l2.png").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(readPng(dir / "l2.png").width, 10);
  r = test::runCli("reproject -q --level 1 " + mip + " --orbit 20,10 --size 30x24 -o " +
                   (dir / "r1.png").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(readPng(dir / "r1.png").height, 24);
  // The baselines: the same levels; the regular one has no normals to reproject.
  for (const char* baseline : {"--discard", "--regular"}) {
    const std::string out = (dir / (std::string(baseline + 2) + ".exr")).string();
    r = test::runCli("mipmap -q " + exr + " " + baseline + " -o " + out);
    ASSERT_EQ(r.exitCode, 0) << r.output;
    r = test::runCli("flatten -q --level 6 " + out + " " + (dir / "top.png").string());
    EXPECT_EQ(r.exitCode, 0) << r.output;
  }
  if (!haveOiiotool()) GTEST_SKIP() << "oiiotool not found: run scripts/install-deps.sh";
  // Levels are OpenEXR parts: oiiotool lists them as subimages and reads each one's samples.
  const auto oiiotool = [](const std::string& args) {
    FILE* pipe = popen(("oiiotool " + args + " 2>&1").c_str(), "r");
    std::string text;
    if (!pipe) return text;
    char buf[4096];
    for (size_t n; (n = fread(buf, 1, sizeof buf, pipe)) > 0;) text.append(buf, n);
    pclose(pipe);
    return text;
  };
  const std::string info = oiiotool("--info -v " + mip);
  EXPECT_NE(info.find("deep float openexr"), std::string::npos) << info;
  EXPECT_NE(info.find("7 subimages: 40x32 [f,f,f,f,f,f,f,f,f], 20x16"), std::string::npos) << info;
  const std::string dump = oiiotool("--dumpdata -a " + mip);
  const size_t at = dump.find("subimage  2:"), end = dump.find("subimage  3:");
  ASSERT_NE(at, std::string::npos) << dump.substr(0, 2000);
  ASSERT_NE(end, std::string::npos);
  uint64_t samples = 0;
  for (size_t p = dump.find("Pixel (", at); p < end; p = dump.find("Pixel (", p + 1))
    samples += std::stoull(dump.substr(dump.find("): ", p) + 3));
  std::vector<uint32_t> normals;
  DeepReadOptions level2;
  level2.part = 2;
  EXPECT_EQ(samples, readDeepExr(mip, normals, nullptr, level2).fragmentCount());
}

TEST(DeepMipmapFile, BadInputIsRefusedInOneLineWritingNothing) {
  const fs::path dir = test::freshCliDir("DeepMipmapFile", "refusals");
  const std::string exr = (dir / "tori.exr").string(), mip = (dir / "mip.exr").string();
  auto r = test::runCli("render --scene tori --size 16x16 -q -o " + (dir / "t.png").string() +
                        " --deep-out " + exr);
  ASSERT_EQ(r.exitCode, 0) << r.output;
  ASSERT_EQ(test::runCli("mipmap -q " + exr + " -o " + mip).exitCode, 0);
  const std::string plain = (dir / "plain.exr").string();
  writeDeepExr(plain, readDeepExr(exr));
  std::vector<uint32_t> normals;
  DeepReadReport report;
  const DeepImage image = readDeepExr(exr, normals, &report);
  const std::string cameraOnly = (dir / "camera.exr").string();
  writeDeepExr(cameraOnly, image, DeepExrGeometry{{}, &*report.camera});
  const fs::path out = dir / "out.exr", png = dir / "out.png";
  struct Case {
    std::string args, says;
  };
  const std::vector<Case> cases = {
      {"mipmap " + plain + " -o " + out.string(), plain + ": has no capture camera"},
      {"mipmap " + cameraOnly + " -o " + out.string(), cameraOnly + ": has no usable normals"},
      {"mipmap " + mip + " -o " + out.string(), mip + ": has 5 parts"},
      {"mipmap " + exr + " --mode 4d -o " + out.string(), "unknown sampling mode '4d'"},
      {"mipmap " + exr + " --discard --regular -o " + out.string(), "two baselines"},
      {"mipmap " + exr + " --regular --mode 3d -o " + out.string(), "--mode builds a deep"},
      {"mipmap " + exr + " --max-fragments 17 -o " + out.string(), "--max-fragments"},
      {"mipmap " + exr + " -o " + png.string(), ".exr"},
      {"flatten " + mip + " --level 5 " + png.string(), mip + ": has no level 5"},
      {"flatten " + exr + " --level 1 " + png.string(), exr + ": has no level 1 (one image"},
      {"reproject " + mip + " --level 9 -o " + png.string(), mip + ": has no level 9"},
  };
  for (const Case& c : cases) {
    r = test::runCli(c.args);
    EXPECT_EQ(r.exitCode, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.says), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
    EXPECT_FALSE(fs::exists(png)) << c.args;
  }
}

}  // namespace
}  // namespace deepimage::mipmap
