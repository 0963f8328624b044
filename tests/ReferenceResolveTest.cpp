// The oracle itself: N planes of known colour and alpha composite to the closed form, whatever
// order they are drawn in; ties break on colour; over and under agree.
#include <gtest/gtest.h>

#include <algorithm>

#include "TestScenes.h"
#include "deepimage/Composite.h"
#include "deepimage/ReferenceResolve.h"
#include "deepimage/Srgb.h"

namespace deepimage::test {
namespace {

struct Layer {
  float z;          // world z; the pixel camera sits at z = 10
  glm::vec4 color;  // exact multiples of 1/255 so RGBA8 packing is lossless
};

Scene layerScene(const std::vector<Layer>& layers, int w, int h) {
  Scene s;
  s.name = "layers";
  for (size_t i = 0; i < layers.size(); ++i) {
    Mesh m;
    const float z = layers[i].z;
    m.positions = {{0, 0, z}, {float(w), 0, z}, {float(w), float(h), z}, {0, float(h), z}};
    m.indices = {0, 1, 2, 0, 2, 3};
    m.material = uint32_t(i);
    s.meshes.push_back(m);
    s.materials.push_back(Material{"layer", layers[i].color, 1.0f, -1});
    s.instances.push_back(Instance{uint32_t(i), glm::mat4(1.0f), std::nullopt});
  }
  return s;
}

glm::vec4 quantized(TestRandom& rng) {
  auto q = [&] { return float(rng.next() % 256) / 255.0f; };
  return {q(), q(), q(), q()};
}

TEST(ReferenceResolve, PlanesCompositeToTheClosedForm) {
  TestRandom rng(3);
  const glm::vec4 background(0.2f, 0.4f, 0.6f, 1.0f);
  for (int n : {1, 2, 7, 64, 300}) {
    std::vector<Layer> layers;
    for (int i = 0; i < n; ++i) layers.push_back({-float(i) * 0.25f, quantized(rng)});
    // Closed form, front (largest z, nearest the camera) to back:
    // C = sum_i c_i a_i prod_{j<i} (1 - a_j) + background prod_j (1 - a_j).
    std::vector<Layer> sorted = layers;
    std::sort(sorted.begin(), sorted.end(), [](auto& a, auto& b) { return a.z > b.z; });
    glm::dvec3 expected(0.0);
    double visibility = 1.0;
    for (const Layer& l : sorted) {
      // Material colours are sRGB: they shade (and composite) as their linear values.
      expected += glm::dvec3(srgbToLinear(glm::vec3(l.color))) * double(l.color.a) * visibility;
      visibility *= 1.0 - double(l.color.a);
    }
    expected += glm::dvec3(background) * visibility;
    // Draw them in a shuffled order: the resolve must not care.
    for (size_t i = layers.size(); i > 1; --i) std::swap(layers[i - 1], layers[rng.next() % i]);
    const DeepImage deep = captureAll(layerScene(layers, 8, 6), pixelView(8, 6), 8, 6);
    ASSERT_EQ(deep.fragmentCount(), uint64_t(8 * 6 * n));
    const Image image = referenceResolve(deep, background);
    for (const glm::vec4& c : image.pixels) {
      EXPECT_NEAR(c.r, expected.r, 2e-5 * n);
      EXPECT_NEAR(c.g, expected.g, 2e-5 * n);
      EXPECT_NEAR(c.b, expected.b, 2e-5 * n);
      EXPECT_NEAR(c.a, 1.0f, 1e-6);
    }
  }
}

TEST(ReferenceResolve, EqualDepthsBreakTiesOnColourNotDrawOrder) {
  const glm::vec4 red(1, 0, 0, 128 / 255.0f), blue(0, 0, 1, 128 / 255.0f);
  const DeepImage ab = captureAll(layerScene({{0, red}, {0, blue}}, 4, 4), pixelView(4, 4), 4, 4);
  const DeepImage ba = captureAll(layerScene({{0, blue}, {0, red}}, 4, 4), pixelView(4, 4), 4, 4);
  const Image ia = referenceResolve(ab, glm::vec4(0, 0, 0, 1));
  const Image ib = referenceResolve(ba, glm::vec4(0, 0, 0, 1));
  for (size_t p = 0; p < ia.pixels.size(); ++p) {
    ASSERT_EQ(ia.pixels[p], ib.pixels[p]);
    // The two colours really were different, so the order mattered and was fixed.
    EXPECT_NE(ia.pixels[p].r, ia.pixels[p].b);
  }
}

TEST(ReferenceResolve, OverBackToFrontMatchesUnderFrontToBack) {
  TestRandom rng(11);
  for (int n : {0, 1, 2, 33, 1000}) {
    std::vector<Fragment> list;
    for (int i = 0; i < n; ++i) list.push_back({uint32_t(rng.next()), rng.uniform(0.1f, 50.0f)});
    std::sort(list.begin(), list.end(), [](auto& a, auto& b) { return a.key() < b.key(); });
    const glm::vec4 bg(0.1f, 0.2f, 0.3f, 1.0f);
    const glm::vec4 over = compositeOver(list, bg);
    const glm::vec4 under = compositeUnder(list, bg);
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(over[c], under[c], 1e-5f) << "n=" << n;
  }
}

TEST(ReferenceResolve, EmptyPixelsShowTheBackground) {
  const DeepImage deep(2, 1, {0, 0, 0}, {});
  const Image image = referenceResolve(deep, glm::vec4(0.5f, 0.25f, 0.125f, 1.0f));
  for (const glm::vec4& c : image.pixels) EXPECT_EQ(c, glm::vec4(0.5f, 0.25f, 0.125f, 1.0f));
}

}  // namespace
}  // namespace deepimage::test
