// The same render twice, and with 1, 2, 3 or 8 threads, is bit-identical: the same fragments in
// the same per-pixel order, and the same resolved image.
#include <gtest/gtest.h>

#include "TestScenes.h"
#include "deepimage/ReferenceResolve.h"

namespace deepimage::test {
namespace {

// Overlapping random triangles in a perspective view, many of them crossing the near plane.
Scene triangleSoup(int count, uint64_t seed) {
  TestRandom rng(seed);
  std::vector<glm::vec3> pos;
  std::vector<uint32_t> idx;
  Scene s;
  for (int i = 0; i < count; ++i) {
    const glm::vec3 c(rng.uniform(-3, 3), rng.uniform(-2, 2), rng.uniform(-8, 2));
    for (int k = 0; k < 3; ++k) {
      pos.push_back(c + glm::vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2)));
      idx.push_back(uint32_t(pos.size() - 1));
    }
  }
  s = triangleScene(pos, idx);
  // Several materials with different colours and alphas.
  s.materials.clear();
  for (int m = 0; m < 4; ++m)
    s.materials.push_back(Material{
        "m",
        glm::vec4(rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0.2f, 0.8f)),
        1.0f, -1});
  Mesh whole = s.meshes[0];
  s.meshes.clear();
  s.instances.clear();
  // Split into one mesh per material so instances interleave.
  for (uint32_t m = 0; m < 4; ++m) {
    Mesh part = whole;
    part.indices.clear();
    for (size_t t = m; t < whole.triangleCount(); t += 4)
      part.indices.insert(part.indices.end(), whole.indices.begin() + std::ptrdiff_t(3 * t),
                          whole.indices.begin() + std::ptrdiff_t(3 * t + 3));
    part.material = m;
    s.meshes.push_back(part);
    s.instances.push_back(Instance{m, glm::mat4(1.0f), std::nullopt});
  }
  return s;
}

TEST(Determinism, SameImageForAnyThreadCountAndRun) {
  const Scene s = triangleSoup(3000, 5);
  View v;
  v.camera.eye = glm::vec3(0, 0, 4);
  v.camera.target = glm::vec3(0, 0, -3);
  v.camera.nearPlane = 0.5f;
  v.camera.farPlane = 30.0f;
  const int w = 160, h = 120;
  const DeepImage reference = captureAll(s, v, w, h, 1, Shading::Lit);
  ASSERT_GT(reference.fragmentCount(), 100000u);
  const Image refImage = referenceResolve(reference, glm::vec4(0, 0, 0, 1));
  for (int threads : {1, 2, 3, 8}) {
    const DeepImage deep = captureAll(s, v, w, h, threads, Shading::Lit);
    ASSERT_EQ(deep.offsets(), reference.offsets()) << threads;
    ASSERT_TRUE(deep.fragments() == reference.fragments()) << threads;
    const Image image = referenceResolve(deep, glm::vec4(0, 0, 0, 1));
    ASSERT_TRUE(image.pixels == refImage.pixels) << threads;
  }
}

}  // namespace
}  // namespace deepimage::test
