// Colour conventions: fragments store sRGB8_ALPHA8 and composite in linear light; PNG is
// straight alpha and sRGB, EXR linear and premultiplied; and OpenImageIO's oiiotool reads what
// deepimage writes, and deepimage what oiiotool writes, at several alpha values.
#include <ImfRgbaFile.h>
#include <gtest/gtest.h>
#include <stb/stb_image.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "deepimage/Composite.h"
#include "deepimage/DeepExr.h"
#include "deepimage/ImageIO.h"
#include "deepimage/Srgb.h"
#include "io/SrgbEncodeFast.h"

namespace deepimage {
namespace {

namespace fs = std::filesystem;

constexpr float kAlphas[] = {0.0f, 0.1f, 0.25f, 0.5f, 0.75f, 1.0f};

fs::path tempDir() {
  const fs::path dir =
      fs::temp_directory_path() / ("deepimage-colour-" + std::to_string(::getpid()) + "-" +
                                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::create_directories(dir);
  return dir;
}

bool haveOiiotool() {
  return std::system("oiiotool --version > /dev/null 2>&1") == 0;
}

int shell(const std::string& cmd) {
  return std::system((cmd + " > /dev/null 2>&1").c_str());
}

// A PNG's bytes as stored (straight), without any colour or alpha handling.
std::vector<uint8_t> pngBytes(const fs::path& path, int& w, int& h) {
  int channels = 0;
  stbi_uc* data = stbi_load(path.c_str(), &w, &h, &channels, 4);
  EXPECT_NE(data, nullptr) << path;
  if (!data) return {};
  std::vector<uint8_t> out(data, data + size_t(w) * size_t(h) * 4);
  stbi_image_free(data);
  return out;
}

std::vector<Imf::Rgba> readExr(const fs::path& path) {
  Imf::RgbaInputFile file(path.c_str());
  const Imath::Box2i dw = file.dataWindow();
  const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
  std::vector<Imf::Rgba> pixels(size_t(w) * size_t(h));
  file.setFrameBuffer(pixels.data() - dw.min.x - dw.min.y * w, 1, size_t(w));
  file.readPixels(dw.min.y, dw.max.y);
  return pixels;
}

// The sRGB code of a straight linear value by the curve, in double.
int srgbCode(double linear) {
  return int(std::lround(255.0 * linearToSrgb(std::clamp(linear, 0.0, 1.0))));
}

// One pixel per alpha of kAlphas: straight linear colour `straight`, stored premultiplied.
Image alphaRamp(glm::vec3 straight) {
  Image image(int(std::size(kAlphas)), 1);
  for (size_t i = 0; i < std::size(kAlphas); ++i)
    image.pixels[i] = glm::vec4(straight * kAlphas[i], kAlphas[i]);
  return image;
}

TEST(ColourTest, TablesFollowTheSrgbCurve) {
  for (uint32_t k = 0; k < 256; ++k) {
    EXPECT_EQ(kSrgbDecode[k], float(srgbToLinear(k / 255.0))) << k;
    if (k > 0) {
      EXPECT_EQ(kSrgbThreshold[k], float(srgbToLinear((k - 0.5) / 255.0))) << k;
    }
    EXPECT_EQ(encodeSrgb8(kSrgbDecode[k]), k) << "code " << k << " does not round-trip";
  }
}

TEST(ColourTest, EncodeRoundsToTheNearestSrgbCode) {
  int checked = 0;
  for (int i = 0; i <= 200000; ++i) {
    const float x = float(i) / 200000.0f;
    const double code = 255.0 * linearToSrgb(double(x));
    if (std::abs(code - std::floor(code) - 0.5) < 1e-3) continue;  // too near a tie to call
    EXPECT_EQ(int(encodeSrgb8(x)), int(std::lround(code))) << x;
    ++checked;
  }
  EXPECT_GT(checked, 199000);
  EXPECT_EQ(encodeSrgb8(std::numeric_limits<float>::quiet_NaN()), 0u);
  EXPECT_EQ(encodeSrgb8(-1.0f), 0u);
  EXPECT_EQ(encodeSrgb8(2.0f), 255u);
  EXPECT_EQ(encodeSrgb8(std::numeric_limits<float>::infinity()), 255u);
  // Alpha stays linear: 0.5 is code 128 in the high byte, colour is encoded.
  EXPECT_EQ(packSrgb8Alpha8({0.5f, 0.0f, 1.0f, 0.5f}),
            188u | (0u << 8) | (255u << 16) | (128u << 24));
}

// The bulk encoder (PNG rows, mip levels) is encodeSrgb8 for every float: all of [0, 1) in
// strides, every threshold and its neighbours, and the specials.
TEST(ColourTest, BulkEncoderEqualsTheSearch) {
  for (uint32_t bits = 0; bits < 0x3f800000u; bits += 127)
    ASSERT_EQ(encodeSrgb8Fast(std::bit_cast<float>(bits)), encodeSrgb8(std::bit_cast<float>(bits)))
        << bits;
  for (uint32_t k = 1; k < 256; ++k)
    for (float x : {std::nextafter(kSrgbThreshold[k], 0.0f), kSrgbThreshold[k],
                    std::nextafter(kSrgbThreshold[k], 2.0f)})
      ASSERT_EQ(encodeSrgb8Fast(x), encodeSrgb8(x)) << k;
  for (float x : {-1.0f, -0.0f, 1.0f, 2.0f, std::numeric_limits<float>::infinity(),
                  -std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()})
    EXPECT_EQ(encodeSrgb8Fast(x), encodeSrgb8(x)) << x;
}

// 50% white over black is half the light: linear 128/255, shown as sRGB code 188, where
// compositing the codes themselves (display space) gives 128; 50% of a mid grey (linear 0.5,
// code 188) over black is linear 0.25: code 137.
TEST(ColourTest, HalfCoverageOverBlackCompositesInLinearLight) {
  const glm::vec4 black(0.0f, 0.0f, 0.0f, 1.0f);
  const Fragment white{packSrgb8Alpha8({1.0f, 1.0f, 1.0f, 0.5f}), 1.0f};
  const Fragment grey{packSrgb8Alpha8({0.5f, 0.5f, 0.5f, 0.5f}), 1.0f};
  EXPECT_EQ(grey.rgba & 0xff, 188u);
  const glm::vec4 w = compositeOver(std::span(&white, 1), black);
  const glm::vec4 g = compositeOver(std::span(&grey, 1), black);
  const float half = 128.0f * (1.0f / 255.0f);  // alpha code 128, as unpackSrgb8Alpha8 reads it
  EXPECT_EQ(w.r, half);
  EXPECT_EQ(compositeUnder(std::span(&white, 1), black), w);
  EXPECT_EQ(g.r, kSrgbDecode[188] * half);
  EXPECT_EQ(encodeSrgb8(w.r), 188u);
  EXPECT_EQ(int(encodeSrgb8(g.r)), srgbCode(double(kSrgbDecode[188]) * (128.0 / 255.0)));

  // Through the PNG writer: the pixel's stored code.
  const fs::path dir = tempDir();
  Image image(2, 1);
  image.pixels = {w, g};
  writePng(dir / "half.png", image);
  int width = 0, height = 0;
  const auto bytes = pngBytes(dir / "half.png", width, height);
  ASSERT_EQ(bytes.size(), 8u);
  EXPECT_EQ(bytes[0], 188);
  EXPECT_EQ(bytes[4], encodeSrgb8(g.r));
  EXPECT_EQ(bytes[3], 255);
  fs::remove_all(dir);
}

TEST(ColourTest, PngIsStraightSrgbAndExrIsLinearPremultiplied) {
  const glm::vec3 straight(0.5f, 0.2f, 0.04f);
  const Image image = alphaRamp(straight);
  const fs::path dir = tempDir();
  writePng(dir / "ramp.png", image);
  writeExr(dir / "ramp.exr", image);
  int w = 0, h = 0;
  const auto bytes = pngBytes(dir / "ramp.png", w, h);
  ASSERT_EQ(bytes.size(), std::size(kAlphas) * 4);
  const auto exr = readExr(dir / "ramp.exr");
  ASSERT_EQ(exr.size(), std::size(kAlphas));
  const Image back = readPng(dir / "ramp.png");
  for (size_t i = 0; i < std::size(kAlphas); ++i) {
    const float a = kAlphas[i];
    SCOPED_TRACE("alpha " + std::to_string(a));
    // PNG: the straight colour's sRGB codes whatever the alpha (none where alpha is 0).
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(int(bytes[4 * i + c]), a > 0.0f ? srgbCode(straight[c]) : 0) << c;
    EXPECT_EQ(int(bytes[4 * i + 3]), int(std::lround(a * 255.0f)));
    // EXR: linear and premultiplied, as given (to half precision).
    EXPECT_NEAR(float(exr[i].r), straight.r * a, 1e-3f);
    EXPECT_NEAR(float(exr[i].g), straight.g * a, 1e-3f);
    EXPECT_NEAR(float(exr[i].a), a, 1e-3f);
    // And readPng inverts writePng: its pixel encodes back to the same codes.
    const glm::vec4 p = back.pixels[i];
    EXPECT_EQ(std::lround(p.a * 255.0f), std::lround(a * 255.0f));
    for (int c = 0; c < 3; ++c)
      EXPECT_EQ(int(encodeSrgb8(p.a > 0.0f ? p[c] / p.a : 0.0f)), int(bytes[4 * i + c])) << c;
  }
  fs::remove_all(dir);
}

// oiiotool turns our linear premultiplied EXR into a straight sRGB PNG: the same bytes as
// ours (within a code, for the EXR's half rounding); and reads our PNG back into the linear
// premultiplied values we started from.
TEST(ColourTest, OiiotoolReadsWhatWeWrite) {
  if (!haveOiiotool()) GTEST_SKIP() << "oiiotool not found: run scripts/install-deps.sh";
  const fs::path dir = tempDir();
  for (const glm::vec3 straight : {glm::vec3(0.5f, 0.2f, 0.04f), glm::vec3(0.9f, 0.01f, 0.3f)}) {
    const Image image = alphaRamp(straight);
    writePng(dir / "ours.png", image);
    writeExr(dir / "ours.exr", image);
    ASSERT_EQ(shell("oiiotool " + (dir / "ours.exr").string() +
                    " --unpremult --colorconvert:unpremult=0 linear sRGB"
                    " --attrib oiio:UnassociatedAlpha 1 -d uint8 -o " +
                    (dir / "theirs.png").string()),
              0);
    ASSERT_EQ(shell("oiiotool --iconfig oiio:UnassociatedAlpha 1 " + (dir / "ours.png").string() +
                    " --colorconvert:unpremult=0 sRGB linear --premult -d half -o " +
                    (dir / "back.exr").string()),
              0);
    int w = 0, h = 0;
    const auto ours = pngBytes(dir / "ours.png", w, h);
    const auto theirs = pngBytes(dir / "theirs.png", w, h);
    const auto back = readExr(dir / "back.exr");
    ASSERT_EQ(ours.size(), theirs.size());
    ASSERT_EQ(back.size(), std::size(kAlphas));
    for (size_t i = 0; i < std::size(kAlphas); ++i) {
      SCOPED_TRACE("alpha " + std::to_string(kAlphas[i]));
      if (kAlphas[i] > 0.0f) {
        for (int c = 0; c < 4; ++c) EXPECT_NEAR(ours[4 * i + c], theirs[4 * i + c], 1) << c;
      }
      const Imf::Rgba& b = back[i];
      const glm::vec4& want = image.pixels[i];
      // Within the 8-bit codes' steps (and half rounding).
      EXPECT_NEAR(float(b.r), want.r, 0.01f * want.a + 2e-3f);
      EXPECT_NEAR(float(b.g), want.g, 0.01f * want.a + 2e-3f);
      EXPECT_NEAR(float(b.b), want.b, 0.01f * want.a + 2e-3f);
      EXPECT_NEAR(float(b.a), want.a, 0.6f / 255.0f);
    }
  }
  fs::remove_all(dir);
}

// oiiotool writes a straight sRGB PNG from a linear premultiplied pattern; readPng gives that
// pattern back, linear and premultiplied.
TEST(ColourTest, WeReadWhatOiiotoolWrites) {
  if (!haveOiiotool()) GTEST_SKIP() << "oiiotool not found: run scripts/install-deps.sh";
  const fs::path dir = tempDir();
  const glm::vec3 straight(0.6f, 0.3f, 0.05f);
  for (const float a : kAlphas) {
    if (a == 0.0f) continue;
    SCOPED_TRACE("alpha " + std::to_string(a));
    const std::string colour = std::to_string(straight.r * a) + "," +
                               std::to_string(straight.g * a) + "," +
                               std::to_string(straight.b * a) + "," + std::to_string(a);
    const fs::path png = dir / "theirs.png";
    ASSERT_EQ(shell("oiiotool --pattern constant:color=" + colour +
                    " 2x2 4 --unpremult --colorconvert:unpremult=0 linear sRGB"
                    " --attrib oiio:UnassociatedAlpha 1 -d uint8 -o " +
                    png.string()),
              0);
    const Image image = readPng(png);
    ASSERT_EQ(image.pixels.size(), 4u);
    // Premultiplied linear: the straight colour's codes (within oiiotool's rounding) and alpha.
    const glm::vec4 p = image.pixels[0];
    EXPECT_EQ(std::lround(p.a * 255.0f), std::lround(a * 255.0f));
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(int(encodeSrgb8(p[c] / p.a)), srgbCode(straight[c]), 1) << c;
  }
  fs::remove_all(dir);
}

// Deep EXR: samples written linear premultiplied (the code's linear value x alpha), read back
// to the same fragment.
TEST(ColourTest, DeepExrSamplesAreLinearPremultiplied) {
  const uint32_t codes[3] = {packSrgb8Alpha8({0.5f, 0.2f, 0.04f, 0.25f}),
                             packSrgb8Alpha8({1.0f, 0.5f, 0.0f, 0.5f}),
                             packSrgb8Alpha8({0.9f, 0.01f, 0.3f, 1.0f})};
  std::vector<Fragment> fragments;
  for (int p = 0; p < 3; ++p) fragments.push_back(Fragment{codes[p], 2.0f + float(p)});
  const DeepImage deep(3, 1, {0, 1, 2, 3}, fragments);
  const fs::path dir = tempDir();
  writeDeepExr(dir / "deep.exr", deep);
  if (haveOiiotool()) {
    ASSERT_EQ(shell("oiiotool " + (dir / "deep.exr").string() +
                    " --flatten --ch R,G,B,A -d half -o " + (dir / "flat.exr").string()),
              0);
    const auto flat = readExr(dir / "flat.exr");
    ASSERT_EQ(flat.size(), 3u);
    for (int p = 0; p < 3; ++p) {
      const glm::vec4 c = unpackSrgb8Alpha8(codes[p]);
      EXPECT_NEAR(float(flat[size_t(p)].r), c.r * c.a, 1e-3f) << p;
      EXPECT_NEAR(float(flat[size_t(p)].g), c.g * c.a, 1e-3f) << p;
      EXPECT_NEAR(float(flat[size_t(p)].a), c.a, 1e-3f) << p;
    }
  }
  const DeepImage back = readDeepExr(dir / "deep.exr");
  for (size_t p = 0; p < 3; ++p) {
    ASSERT_EQ(back.count(p), 1u);
    EXPECT_EQ(back.pixel(p)[0].rgba, codes[p]) << p;
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace deepimage
