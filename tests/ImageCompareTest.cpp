// The comparison metrics against ImageMagick's `compare` on the same files, SSIM against an
// independently computed value, and the `deepimage compare` command's output and errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "CliRunner.h"
#include "deepimage/ImageIO.h"
#include "deepimage/Srgb.h"
#include "util/ImageCompare.h"

namespace deepimage {
namespace {

std::filesystem::path tempDir() {
  return test::cliTempDir("compare");
}

// Deterministic noise in [0, 1).
struct Lcg {
  uint32_t s;
  float next() {
    s = s * 1664525u + 1013904223u;
    return float(s >> 8) / float(1u << 24);
  }
};

Image randomImage(int w, int h, uint32_t seed, bool alpha) {
  Image img(w, h);
  Lcg r{seed};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float g = float(x + y) / float(w + h);
      img.at(x, y) = glm::vec4(g, 0.5f * r.next() + 0.25f, 1.0f - g, alpha ? r.next() : 1.0f);
    }
  return img;
}

Image perturbed(const Image& in, uint32_t seed, float amount) {
  Image out = in;
  Lcg r{seed};
  for (glm::vec4& c : out.pixels)
    c = glm::clamp(c + amount * (glm::vec4(r.next(), r.next(), r.next(), r.next()) - 0.5f),
                   glm::vec4(0.0f), glm::vec4(1.0f));
  return out;
}

// ImageMagick prints "ABSOLUTE (NORMALISED)" on stderr; PSNR prints one number.
double imageMagick(const std::string& metric, const std::filesystem::path& a,
                   const std::filesystem::path& b) {
  const std::string cmd =
      "compare -metric " + metric + " '" + a.string() + "' '" + b.string() + "' null: 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return NAN;
  char buf[256] = {};
  const size_t n = fread(buf, 1, sizeof buf - 1, pipe);
  pclose(pipe);
  const std::string out(buf, n);
  const size_t open = out.find('(');
  try {
    return open != std::string::npos ? std::stod(out.substr(open + 1)) : std::stod(out);
  } catch (const std::exception&) {
    ADD_FAILURE() << "ImageMagick's compare (scripts/install-deps.sh installs it) said: " << out;
    return NAN;
  }
}

TEST(ImageCompare, FuzzRmseAndPsnrMatchImageMagick) {
  const auto dir = tempDir();
  struct Pair {
    const char* name;
    bool alpha;
    float amount;
  };
  for (const Pair& p : {Pair{"opaque", false, 0.1f}, Pair{"alpha", true, 0.1f},
                        Pair{"alpha-far", true, 0.8f}, Pair{"opaque-near", false, 0.01f}}) {
    SCOPED_TRACE(p.name);
    const Image a = randomImage(48, 40, 7, p.alpha);
    const Image b = perturbed(a, 99, p.amount);
    const auto pa = dir / (std::string(p.name) + "-a.png");
    const auto pb = dir / (std::string(p.name) + "-b.png");
    writePng(pa, a);
    writePng(pb, b);
    const util::ImageDifference d =
        util::compareImages(util::readPremultiplied(pa), util::readPremultiplied(pb));
    ASSERT_GT(d.fuzz, 0.0);
    EXPECT_NEAR(d.fuzz, imageMagick("fuzz", pa, pb), 2e-6);
    EXPECT_NEAR(d.rmse, imageMagick("rmse", pa, pb), 2e-6);
    EXPECT_NEAR(d.mse, imageMagick("mse", pa, pb), 2e-6);
    EXPECT_NEAR(d.psnr, imageMagick("psnr", pa, pb), 1e-3);  // it prints 5 significant digits
  }
}

TEST(ImageCompare, EqualImagesHaveNoDifference) {
  const Image a = randomImage(32, 24, 3, true);
  const util::ImageDifference d = util::compareImages(a, a);
  EXPECT_EQ(d.fuzz, 0.0);
  EXPECT_EQ(d.pixelsOver, 0u);
  EXPECT_TRUE(std::isinf(d.psnr));
  EXPECT_NEAR(d.ssim, 1.0, 1e-12);
}

// The pattern and blur of tests/reference/ssim_blur_reference.py, which computes SSIM with a
// full 2-D window and explicit sums (numpy) and prints 0.956927210889.
TEST(ImageCompare, SsimOfABlurredCopyMatchesTheReference) {
  const int w = 40, h = 32;
  Image img(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double v = 0.5 + 0.4 * std::sin(0.7 * x + 0.3 * y) * std::cos(0.45 * y);
      if (x >= 20) v = std::min(v + 0.1, 1.0);
      img.at(x, y) = glm::vec4(float(v), float(v), float(v), 1.0f);
    }
  Image blur(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      double s = 0.0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          s += img.at(std::clamp(x + dx, 0, w - 1), std::clamp(y + dy, 0, h - 1)).r;
      const float v = float(s / 9.0);
      blur.at(x, y) = glm::vec4(v, v, v, 1.0f);
    }
  EXPECT_NEAR(util::ssimChannel(img, blur, 0), 0.956927210889, 1e-9);
  EXPECT_NEAR(util::compareImages(img, blur).ssim, 0.956927210889, 1e-9);
  EXPECT_NEAR(util::ssimChannel(img, img, 0), 1.0, 1e-12);
}

TEST(ImageCompare, ShareOverThresholdCountsPixels) {
  Image a(10, 10, glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
  Image b = a;
  b.at(1, 1).g += 2.0f / 255.0f;  // exactly at the threshold: not over
  b.at(2, 2).r += 3.0f / 255.0f;
  b.at(3, 3).a -= 0.5f;
  const util::ImageDifference d = util::compareImages(a, b);
  EXPECT_EQ(d.pixelsOver, 2u);
  EXPECT_DOUBLE_EQ(d.shareOver, 0.02);
  EXPECT_TRUE(std::isnan(d.ssim));  // 10x10 is under the 11x11 window
}

TEST(ImageCompare, FlatExrReadsBackPremultiplied) {
  const auto path = tempDir() / "flat.exr";
  Image a(5, 3);
  for (size_t i = 0; i < a.pixels.size(); ++i)
    a.pixels[i] = glm::vec4(0.25f, 0.5f, float(i) / 16.0f, 0.75f);  // exact in half floats
  writeExr(path, a);
  const Image b = util::readPremultiplied(path);
  ASSERT_EQ(b.width, 5);
  ASSERT_EQ(b.height, 3);
  EXPECT_EQ(b.pixels, a.pixels);
}

TEST(CompareCli, PrintsOneMetricWritesJsonAndDiff) {
  const auto dir = tempDir();
  const Image a = randomImage(24, 24, 11, false);
  const Image b = perturbed(a, 5, 0.2f);
  writePng(dir / "a.png", a);
  writePng(dir / "b.png", b);
  const auto json = dir / "cmp.json";
  const auto diff = dir / "diff.png";
  const std::string files = (dir / "a.png").string() + " " + (dir / "b.png").string();
  const test::CliResult one = test::runCli("compare " + files + " --metric fuzz");
  ASSERT_EQ(one.exitCode, 0) << one.output;
  EXPECT_NEAR(std::stod(one.output), imageMagick("fuzz", dir / "a.png", dir / "b.png"), 1e-6);

  const test::CliResult all =
      test::runCli("compare " + files + " --json " + json.string() + " --diff " + diff.string());
  ASSERT_EQ(all.exitCode, 0) << all.output;
  EXPECT_NE(all.output.find("ssim"), std::string::npos) << all.output;
  std::ifstream in(json);
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_NEAR(j["fuzz"].get<double>(), std::stod(one.output), 1e-8);
  EXPECT_GT(j["share_over"].get<double>(), 0.5);
  EXPECT_LT(j["ssim"].get<double>(), 1.0);
  const Image d = readPng(diff);
  EXPECT_EQ(d.width, 24);
  // The difference of the values as stored, written as a PNG (sRGB-encoded) and read back.
  const float want = std::abs(util::readPremultiplied(dir / "a.png").pixels[7].r -
                              util::readPremultiplied(dir / "b.png").pixels[7].r);
  EXPECT_LE(std::abs(int(encodeSrgb8(d.pixels[7].r)) - int(encodeSrgb8(want))), 1);
}

TEST(CompareCli, RefusesMismatchedSizesAndUnknownMetrics) {
  const auto dir = tempDir();
  writePng(dir / "small.png", Image(4, 4));
  writePng(dir / "big.png", Image(5, 4));
  const auto json = dir / "never.json";
  const test::CliResult r = test::runCli("compare " + (dir / "small.png").string() + " " +
                                         (dir / "big.png").string() + " --json " + json.string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("differ in size"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(json));
  const test::CliResult m = test::runCli("compare " + (dir / "small.png").string() + " " +
                                         (dir / "small.png").string() + " --metric nope");
  EXPECT_EQ(m.exitCode, 2) << m.output;
  EXPECT_NE(m.output.find("unknown metric 'nope'"), std::string::npos) << m.output;
  const test::CliResult missing =
      test::runCli("compare " + (dir / "none.png").string() + " " + (dir / "small.png").string());
  EXPECT_EQ(missing.exitCode, 2) << missing.output;
  EXPECT_NE(missing.output.find("none.png"), std::string::npos) << missing.output;
}

}  // namespace
}  // namespace deepimage
