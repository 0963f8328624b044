#pragma once
// Small scenes with known answers, built in code for the tests.
#include <cstdint>
#include <glm/glm.hpp>
#include <optional>
#include <string>
#include <vector>

#include "deepimage/DeepImage.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Scene.h"
#include "deepimage/Technique.h"

namespace deepimage::test {

// An orthographic view in which world x and y are window pixels: (0, 0) is the bottom-left
// corner of the image and (width, height) the top-right; the camera looks down -z from z = 10.
View pixelView(int width, int height);

// One mesh of the given triangles with an unlit-friendly opaque white material.
Scene triangleScene(std::vector<glm::vec3> positions, std::vector<uint32_t> indices,
                    glm::vec4 color = glm::vec4(1.0f));

// A deterministic pseudo-random generator for test inputs (splitmix64).
class TestRandom {
 public:
  explicit TestRandom(uint64_t seed) : mState(seed) {}
  uint64_t next();
  float uniform(float lo, float hi);  // [lo, hi)

 private:
  uint64_t mState;
};

// The files a library scene reads from the data directory or cache (none for procedural
// scenes). Throws Error for a real-mesh scene this list does not know, so a new one is added.
std::vector<std::string> dataFilesOf(const std::string& scene);

// The library scene `name`, with the data set that DEEPIMAGE_DATA (or the default) points at;
// nothing, and which file is missing in `missing`, when its data is not there (callers
// GTEST_SKIP() with "data missing: "; the CI run fails such skips). The data is looked for
// first: a loader error on data that is present throws, and fails the test.
std::optional<Scene> sceneIfDataPresent(const std::string& name, std::string& missing);

// Renders and returns every fragment, in primitive order per pixel.
DeepImage captureAll(const Scene& scene, const View& view, int width, int height, int threads = 0,
                     Shading shading = Shading::Unlit, CullMode cull = CullMode::None);

// Every technique a user can select that must match the reference: the thesis's grid with and
// without PRESORT, and the peers' sorts.
inline std::vector<Technique> exactTechniques() {
  std::vector<Technique> all = allTechniques(true);
  for (const Technique& t : peerTechniques()) all.push_back(t);
  return all;
}

}  // namespace deepimage::test
