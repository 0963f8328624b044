// Reversing a scene's primitive order reverses every pixel's arrival order: the order-dependent
// approximations (MLAB, the k-buffer, AT) then give another image, WBOIT and MBOIT and the exact
// resolve the same one.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include "TestScenes.h"
#include "deepimage/ApproxOit.h"
#include "deepimage/Lfb.h"
#include "deepimage/Technique.h"

namespace deepimage {
namespace {

// Eight half-transparent quads over a 6x6 image, arriving out of depth order, the first two in
// one mesh, so that the reversal must reverse triangles within a mesh as well as the instances.
constexpr uint32_t kQuads = 8;
Scene stackedQuads() {
  Scene s;
  s.name = "stacked";
  auto quad = [](Mesh& m, float z) {
    const uint32_t base = uint32_t(m.positions.size());
    for (glm::vec3 p :
         {glm::vec3(-1, -1, z), glm::vec3(7, -1, z), glm::vec3(7, 7, z), glm::vec3(-1, 7, z)})
      m.positions.push_back(p);
    for (uint32_t i : {0u, 1u, 2u, 0u, 2u, 3u}) m.indices.push_back(base + i);
  };
  const float z[kQuads] = {-1.0f, -8.0f, -2.0f, -5.0f, 0.0f, -3.5f, -6.5f, -0.5f};
  const float alpha[kQuads] = {0.5f, 0.8f, 0.3f, 0.6f, 0.45f, 0.7f, 0.35f, 0.55f};
  const glm::vec3 rgb[4] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  for (uint32_t i = 1; i < kQuads; ++i) {  // quads 0 and 1 share mesh 0
    Mesh m;
    m.material = i - 1;
    if (i == 1) quad(m, z[0]);
    quad(m, z[i]);
    s.meshes.push_back(m);
    s.materials.push_back(Material{"m", glm::vec4(rgb[i % 4], alpha[i]), 1.0f, -1});
    s.instances.push_back(Instance{i - 1, glm::mat4(1.0f), std::nullopt});
  }
  return s;
}

struct Captured {
  DeepImage arrival;
  Image exact;
};

Captured capture(const Scene& scene) {
  RasterOptions raster;
  raster.width = 6;
  raster.height = 6;
  raster.shading = Shading::Unlit;
  const auto lfb = makeLfb(LfbLayout::Linearized);
  captureLfb(*lfb, scene, test::pixelView(6, 6), raster);
  ResolveOptions exact;
  exact.technique = parseTechnique("BMA-RBS-L");
  DeepImage arrival = lfb->toDeepImage();
  return {std::move(arrival), resolveLfb(*lfb, scene.background, exact)};
}

float largestDifference(const Image& a, const Image& b) {
  float d = 0.0f;
  for (size_t p = 0; p < a.pixels.size(); ++p)
    for (int c = 0; c < 4; ++c) d = std::max(d, std::abs(a.pixels[p][c] - b.pixels[p][c]));
  return d;
}

TEST(ApproxOitOrder, ReversingTheScenesPrimitivesReversesEveryPixelsList) {
  const Scene scene = stackedQuads();
  const Captured forward = capture(scene), backward = capture(reversePrimitiveOrder(scene));
  ASSERT_EQ(forward.arrival.depthComplexity().peak, kQuads);
  for (size_t p = 0; p < forward.arrival.pixelCount(); ++p) {
    const auto a = forward.arrival.pixel(p), b = backward.arrival.pixel(p);
    ASSERT_EQ(a.size(), size_t(kQuads));
    ASSERT_EQ(b.size(), a.size());
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i].rgba, b[a.size() - 1 - i].rgba) << "pixel " << p;
      EXPECT_EQ(a[i].depth, b[a.size() - 1 - i].depth) << "pixel " << p;
    }
  }
  // Neither order is depth order, so the scene tests what the methods do with arrival order.
  const auto byDepth = [](const Fragment& a, const Fragment& b) { return a.depth < b.depth; };
  const auto f0 = forward.arrival.pixel(0), b0 = backward.arrival.pixel(0);
  EXPECT_FALSE(std::is_sorted(f0.begin(), f0.end(), byDepth));
  EXPECT_FALSE(std::is_sorted(b0.begin(), b0.end(), byDepth));
  EXPECT_EQ(forward.exact.pixels, backward.exact.pixels);  // exactness: order plays no part
}

TEST(ApproxOitOrder, ReversalChangesMlabKBufferAndAtButNotWboitOrMoments) {
  const Scene scene = stackedQuads();
  const Captured forward = capture(scene), backward = capture(reversePrimitiveOrder(scene));
  for (const char* name :
       {"MLAB:k=2", "MLAB:k=4", "KBUFFER:k=2", "KBUFFER:k=4", "AT:nodes=2", "AT:nodes=3"}) {
    const ApproxTechnique t = parseApproxTechnique(name);
    ASSERT_TRUE(t.orderDependent()) << name;
    EXPECT_GT(largestDifference(resolveApprox(forward.arrival, scene.background, t),
                                resolveApprox(backward.arrival, scene.background, t)),
              1e-3f)
        << name;
  }
  for (const char* name : {"WBOIT:weight=eq7", "WBOIT:weight=eq10", "MBOIT:moments=4",
                           "MBOIT:moments=8", "MBOIT:trig=3", "MLAB:k=8", "KBUFFER:k=8"}) {
    ApproxTechnique t = parseApproxTechnique(name);
    t.nearPlane = 1.0f;
    t.farPlane = 100.0f;
    EXPECT_LE(largestDifference(resolveApprox(forward.arrival, scene.background, t),
                                resolveApprox(backward.arrival, scene.background, t)),
              1e-6f)
        << name;
  }
}

}  // namespace
}  // namespace deepimage
