// Bright light for depth of field (DofHdr.h): the RGB9E5 side stream, the emission pass that
// fills it, HFR and the reference carrying colour above 1, and `emission` in the JSON format.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "DofTestScenes.h"
#include "TestScenes.h"
#include "deepimage/DofHdr.h"
#include "deepimage/DofHfr.h"
#include "deepimage/DofLayers.h"
#include "deepimage/DofRays.h"
#include "deepimage/DofReference.h"
#include "deepimage/Error.h"
#include "deepimage/SceneLoader.h"

namespace deepimage {
namespace {

namespace fs = std::filesystem;

TEST(DofHdr, Rgb9e5KeepsNineBitsOfTheLargestChannel) {
  EXPECT_EQ(packRgb9e5(glm::vec3(0.0f)), 0u);
  EXPECT_EQ(unpackRgb9e5(0u), glm::vec3(0.0f));
  for (const glm::vec3 c : {glm::vec3(1.0f, 0.5f, 0.25f), glm::vec3(40.0f, 34.0f, 22.0f),
                            glm::vec3(0.003f, 0.0f, 0.001f), glm::vec3(1000.0f, 1.0f, 0.0f)}) {
    const glm::vec3 back = unpackRgb9e5(packRgb9e5(c));
    const float largest = std::max({c.r, c.g, c.b});
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(back[i], c[i], largest / 512.0f) << c[i];
  }
  EXPECT_NEAR(unpackRgb9e5(packRgb9e5(glm::vec3(1e9f))).r, 65408.0f, 1.0f);  // clamps
  EXPECT_EQ(unpackRgb9e5(packRgb9e5(glm::vec3(-3.0f, 2.0f, 0.0f))).r, 0.0f);
}

TEST(DofHdr, EmissionSceneKeepsOnlyTheExtraLight) {
  Scene s;
  s.background = glm::vec4(0.1f, 0.1f, 0.1f, 1.0f);
  s.materials = {Material{"wall", {0.5f, 0.6f, 0.7f, 1.0f}, 0.5f, -1},
                 Material{"lamp", {1.0f, 0.8f, 0.6f, 1.0f}, 1.0f, -1, 21.0f},
                 Material{"dim", {1.0f, 1.0f, 1.0f, 0.5f}, 1.0f, -1, 11.0f}};
  EXPECT_EQ(largestEmission(s), 21.0f);
  float scale = 0.0f;
  const Scene e = emissionScene(s, &scale);
  EXPECT_EQ(scale, 20.0f);
  EXPECT_EQ(e.background, glm::vec4(0.0f));
  EXPECT_EQ(glm::vec3(e.materials[0].baseColor), glm::vec3(0.0f));
  EXPECT_EQ(e.materials[0].opacity, 0.5f);  // the wall still hides what is behind it
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(e.materials[1].baseColor[c], s.materials[1].baseColor[c], 1e-6f);
  // Half the extra light of the brightest, in linear light: 10 / 20 of white.
  EXPECT_NEAR(srgbToLinear(double(e.materials[2].baseColor.r)), 0.5, 1e-5);
  EXPECT_EQ(e.materials[2].baseColor.a, 0.5f);
  Scene dark;
  dark.materials = {Material{"wall", glm::vec4(1.0f), 1.0f, -1}};
  emissionScene(dark, &scale);
  EXPECT_EQ(scale, 0.0f);
}

// An unlit lamp square (emission 30) half over a grey wall, looked at down -z.
Scene lampScene(float emission) {
  Scene s = test::triangleScene({{0, 0, 0}, {16, 0, 0}, {16, 16, 0}, {0, 16, 0}},
                                {0, 1, 2, 0, 2, 3}, glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
  Mesh lamp;
  lamp.positions = {{4.2f, 4.2f, 1}, {8.2f, 4.2f, 1}, {8.2f, 8.2f, 1}, {4.2f, 8.2f, 1}};
  lamp.indices = {0, 1, 2, 0, 2, 3};
  lamp.material = 1;
  s.materials.push_back(Material{"lamp", {1.0f, 0.9f, 0.7f, 1.0f}, 1.0f, -1, emission});
  s.meshes.push_back(lamp);
  s.instances.push_back(Instance{1, glm::mat4(1.0f), std::nullopt});
  return s;
}

TEST(DofHdr, CaptureAddsTheEmittedLightBesideTheFragments) {
  const Scene s = lampScene(30.0f);
  RasterOptions raster;
  raster.width = raster.height = 16;
  raster.threads = 2;
  raster.shading = Shading::Unlit;
  const DofDeepImage hdr = captureHdrDeepImage(s, test::pixelView(16, 16), raster);
  ASSERT_EQ(hdr.hdr.size(), hdr.deep.fragmentCount());
  const glm::vec3 lamp = srgbToLinear(glm::vec3(1.0f, 0.9f, 0.7f));
  int lit = 0;
  for (size_t p = 0; p < hdr.deep.pixelCount(); ++p) {
    const auto frags = hdr.deep.pixel(p);
    for (size_t i = 0; i < frags.size(); ++i) {
      const size_t at = hdr.deep.offsets()[p] + i;
      const glm::vec3 colour =
          glm::vec3(unpackSrgb8Alpha8(frags[i].rgba)) + unpackRgb9e5(hdr.hdr[at]);
      if (hdr.hdr[at] == 0) {
        EXPECT_NEAR(colour.r, srgbToLinear(0.5), 3e-3);  // the wall: its own colour
        continue;
      }
      ++lit;
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(colour[c], 30.0f * lamp[c], 0.01f * 30.0f) << p;
    }
  }
  EXPECT_EQ(lit, 16);  // pixel centres 4.5 .. 7.5 each way
  // Without emission: no stream, and the same sorted fragments.
  const DofDeepImage ldr = captureHdrDeepImage(lampScene(1.0f), test::pixelView(16, 16), raster);
  EXPECT_TRUE(ldr.hdr.empty());
  EXPECT_EQ(ldr.deep.offsets(), hdr.deep.offsets());
}

TEST(DofHdr, HfrCarriesTheLightOfABrightPoint) {
  // One fragment, 25 times white by its stream, out of focus: all 25 of it spread over the disc.
  constexpr int w = 48, h = 48;
  const DeepImage deep = test::brightPoint(w, h, 24, 24, 3.0f);
  const std::vector<uint32_t> stream{packRgb9e5(glm::vec3(24.0f))};
  const ThinLens lens = test::dofLensFor(8.0f, 3.0f, h);  // CoC radius 8 at the point
  HfrOptions o;
  o.hdr = stream;
  const Image out = renderHfr(deep, lens, o);
  float light = 0.0f, alpha = 0.0f, brightest = 0.0f;
  for (const glm::vec4& p : out.pixels)
    light += p.r, alpha += p.a, brightest = std::max(brightest, p.r);
  EXPECT_NEAR(alpha, 1.0f, 0.02f);
  EXPECT_NEAR(light, 25.0f, 0.5f);
  EXPECT_LT(brightest, 1.0f);  // spread over about 200 pixels
  o.hdr = {};
  EXPECT_NEAR(renderHfr(deep, lens, o).pixels[size_t(24 * w + 24)].r * 25.0f,
              out.pixels[size_t(24 * w + 24)].r, 0.02f);
  std::vector<uint32_t> wrong(2, 0);
  o.hdr = wrong;
  EXPECT_THROW(renderHfr(deep, lens, o), Error);
}

// The same point through Rays and Layers: the stream reaches their depth-peeled layers.
TEST(DofHdr, RaysAndLayersCarryTheLightOfABrightPoint) {
  constexpr int w = 48, h = 48;
  const DeepImage deep = test::brightPoint(w, h, 24, 24, 3.0f);
  const std::vector<uint32_t> stream{packRgb9e5(glm::vec3(24.0f))};
  const ThinLens lens = test::dofLensFor(8.0f, 3.0f, h);  // CoC radius 8 at the point
  const auto total = [](const Image& image) {
    float light = 0.0f, alpha = 0.0f;
    for (const glm::vec4& p : image.pixels) light += p.r, alpha += p.a;
    return glm::vec2(light, alpha);
  };
  RaysOptions rays;
  rays.rays = 256;
  rays.hdr = stream;
  LayersOptions layers;
  layers.hdr = stream;
  for (const Image& out : {renderRays(deep, lens, rays), renderLayers(deep, lens, layers)}) {
    const glm::vec2 t = total(out);
    EXPECT_NEAR(t.y, 1.0f, 0.1f);
    EXPECT_NEAR(t.x, 25.0f * t.y, 0.05f * 25.0f);  // 25 times white, all of it spread
  }
  rays.hdr = {};
  layers.hdr = {};
  EXPECT_NEAR(total(renderRays(deep, lens, rays)).x, total(renderRays(deep, lens, rays)).y, 1e-4f);
  EXPECT_NEAR(total(renderLayers(deep, lens, layers)).x, 1.0f, 1e-3f);
  std::vector<uint32_t> wrong(2, 0);
  layers.hdr = wrong;
  EXPECT_THROW(renderLayers(deep, lens, layers), Error);
}

TEST(DofHdr, ReferenceShadesEmissionTheSameWay) {
  // The in-focus lamp is its emission times its colour; the wall around it is unchanged.
  Scene s = lampScene(30.0f);
  View v;
  v.name = "p";
  v.camera.eye = {8.0f, 8.0f, 9.0f};
  v.camera.target = {8.0f, 8.0f, 0.0f};
  v.camera.fovYDegrees = 60.0f;
  v.camera.nearPlane = 0.5f;
  v.camera.farPlane = 50.0f;
  const ThinLens lens({.apertureDiameter = 0.02f, .focusDistance = 8.0f}, 60.0f, 32);
  DofReferenceOptions o;
  o.width = o.height = 32;
  o.samples = 4;
  o.threads = 2;
  o.shading = Shading::Unlit;
  const Image hdr = renderDofReference(s, v, lens, o);
  const Image ldr = renderDofReference(lampScene(1.0f), v, lens, o);
  const glm::vec3 lamp = srgbToLinear(glm::vec3(1.0f, 0.9f, 0.7f));
  int bright = 0;
  for (size_t p = 0; p < hdr.pixels.size(); ++p) {
    if (ldr.pixels[p].g > 0.7f) {  // the lamp
      ++bright;
      EXPECT_NEAR(hdr.pixels[p].g, 30.0f * lamp.g, 0.3f) << p;
    } else if (ldr.pixels[p].g < 0.3f && ldr.pixels[p].g > 0.15f) {  // the wall, far from it
      EXPECT_NEAR(hdr.pixels[p].g, ldr.pixels[p].g, 1e-5f) << p;
    }
  }
  EXPECT_GT(bright, 20);
}

TEST(DofHdr, ToneMapBringsTheBrightestToWhiteAndKeepsOrder) {
  Image ldr(3, 1);
  ldr.pixels = {{0.2f, 0.5f, 1.0f, 1.0f}, {0.0f, 0.0f, 0.0f, 0.0f}, {0.9f, 0.9f, 0.9f, 1.0f}};
  const Image before = ldr;
  toneMapForDisplay(ldr);
  EXPECT_EQ(ldr.pixels, before.pixels);  // nothing above 1: as it is
  Image hdr(4, 1);
  hdr.pixels = {{40.0f, 40.0f, 40.0f, 1.0f},
                {2.0f, 2.0f, 2.0f, 1.0f},
                {0.5f, 0.25f, 0.1f, 1.0f},
                {0.1f, 0.1f, 0.1f, 1.0f}};
  toneMapForDisplay(hdr);
  EXPECT_NEAR(hdr.pixels[0].g, 1.0f, 1e-5f);  // the white point
  EXPECT_GT(hdr.pixels[1].g, hdr.pixels[2].g);
  EXPECT_LT(hdr.pixels[1].g, 1.0f);
  EXPECT_NEAR(hdr.pixels[2].r / hdr.pixels[2].g, 2.0f, 1e-4f);  // hue kept
  EXPECT_NEAR(hdr.pixels[3].r, 0.1f * 1.00006f / 1.1f, 1e-4f);  // Reinhard: L (1 + L/W^2) / (1 + L)
  EXPECT_EQ(hdr.pixels[3].a, 1.0f);
}

TEST(DofHdr, JsonMaterialsTakeAnEmission) {
  const fs::path dir = fs::temp_directory_path() / ("deepimage-dofhdr-" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "tri.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  auto write =
      [&](const std::string& emission) {
        std::ofstream(dir / "s.json")
            << R"({"materials": [{"name": "lamp", "emission": )" + emission +
                   R"(}], "objects": [{"mesh": "tri.obj", "material": "lamp"}]})";
      };
  write("12.5");
  const Scene s = loadJsonScene(dir / "s.json", DataPaths{fs::path(), fs::path()});
  EXPECT_EQ(s.materials.at(0).emission, 12.5f);
  for (const std::string bad : {"0.5", "\"bright\""}) {
    write(bad);
    try {
      loadJsonScene(dir / "s.json", DataPaths{fs::path(), fs::path()});
      ADD_FAILURE() << bad;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("materials[0].emission"), std::string::npos) << e.what();
    }
  }
  std::error_code ec;
  fs::remove_all(dir, ec);
}

}  // namespace
}  // namespace deepimage
