// Smoke particles, thesis section 4.4 (Fig 4.4(b), Table 4.2): 13,468 polygons (6,734
// camera-facing quads) with a soft radial alpha texture, rising in a widening plume. Most of
// the frame is empty or shallow while the dense base of the plume is very deep (thesis: peak
// 136, 10M fragments at 1680x1050; here peak ~143, ~13M fragments at 1920x1080), the skewed
// distribution that backwards memory allocation exploits.
#include <algorithm>
#include <cmath>

#include "scene/procedural/MeshBuilder.h"
#include "scene/procedural/ProceduralScenes.h"
#include "scene/procedural/Random.h"

namespace deepimage::procedural {

namespace {

constexpr uint64_t kSeed = 0x5A0CE5ull;
constexpr int kParticles = 6734;  // 13,468 triangles, the thesis's polygon count
constexpr int kBands = 4;         // height bands, each its own grey
constexpr int kTextureSize = 128;
constexpr float kHeight = 12.0f;
constexpr float kPuffBase = 0.13f;    // half-size of a puff at the source
constexpr float kPuffGrowth = 0.42f;  // and how much it grows by the top

Texture makePuffTexture() {
  std::vector<uint8_t> rgba(static_cast<size_t>(kTextureSize) * kTextureSize * 4);
  for (int y = 0; y < kTextureSize; ++y) {
    for (int x = 0; x < kTextureSize; ++x) {
      const float u = (static_cast<float>(x) + 0.5f) / kTextureSize * 2.0f - 1.0f;
      const float v = (static_cast<float>(y) + 0.5f) / kTextureSize * 2.0f - 1.0f;
      const float r2 = u * u + v * v;
      // A soft falloff to exactly zero at the rim, with a little lumpiness inside.
      const float falloff = r2 < 1.0f ? (1.0f - r2) * (1.0f - r2) : 0.0f;
      const float lumps =
          0.85f + 0.15f * std::sin(7.0f * u + 3.0f * v) * std::cos(5.0f * v - 2.0f * u);
      const float alpha = std::clamp(falloff * lumps, 0.0f, 1.0f);
      const float shade = 0.8f + 0.2f * (1.0f - std::clamp(r2, 0.0f, 1.0f));
      uint8_t* p = &rgba[(static_cast<size_t>(y) * kTextureSize + x) * 4];
      p[0] = p[1] = p[2] = static_cast<uint8_t>(std::lround(255.0f * shade));
      p[3] = static_cast<uint8_t>(std::lround(255.0f * alpha));
    }
  }
  return Texture("smoke-puff", kTextureSize, kTextureSize, std::move(rgba));
}

}  // namespace

Scene makeSmoke(const DataPaths& /*data*/) {
  Scene scene;
  scene.name = "smoke";
  setStandardLook(scene);
  scene.textures.push_back(makePuffTexture());

  const View standard =
      perspectiveView("default", {2.5f, 6.3f, 20.5f}, {2.5f, 6.3f, 0.0f}, 45.0f, 1.0f, 100.0f);
  // Billboards lie in the default view's image plane: its right and up axes.
  const glm::vec3 forward = glm::normalize(standard.camera.target - standard.camera.eye);
  const glm::vec3 right = glm::normalize(glm::cross(forward, standard.camera.up));
  const glm::vec3 up = glm::cross(right, forward);

  std::vector<MeshBuilder> bands;
  for (int b = 0; b < kBands; ++b) {
    const float grey = 0.5f + 0.1f * static_cast<float>(b);
    const uint32_t material = addMaterial(scene, "smoke" + std::to_string(b),
                                          glm::vec3(grey, grey, grey * 1.03f), 0.6f, 0);
    bands.emplace_back("smoke" + std::to_string(b), material);
    bands.back().reserve(4 * kParticles / kBands + 64, 2 * kParticles / kBands + 32);
  }

  Random rng(kSeed);
  for (int i = 0; i < kParticles; ++i) {
    // More particles low down, where the plume is narrow: that is where it gets deep.
    const float t = std::pow(rng.uniform(), 1.25f);
    const float y = kHeight * t;
    // The plume drifts with the wind and sways; it widens and its puffs grow as it rises.
    const glm::vec3 axis(3.0f * t * t + 0.4f * std::sin(2.5f * y * 0.3f), y,
                         0.3f * std::cos(1.7f * y * 0.3f));
    const float spread = 0.35f + 2.8f * t;
    const glm::vec3 offset(spread * 0.5f * rng.normal(), 0.3f * rng.normal(),
                           spread * 0.5f * rng.normal());
    const glm::vec3 centre = axis + offset;
    const float half = (kPuffBase + kPuffGrowth * t) * rng.uniform(0.8f, 1.2f);
    // A random in-plane rotation hides the repeated texture.
    const float angle = rng.uniform(0.0f, 6.28318530718f);
    const glm::vec3 du = half * (std::cos(angle) * right + std::sin(angle) * up);
    const glm::vec3 dv = half * (-std::sin(angle) * right + std::cos(angle) * up);
    // Dithered band boundaries, so the greys blend instead of stepping.
    const int band =
        std::clamp(static_cast<int>(t * kBands + rng.uniform(-0.6f, 0.6f)), 0, kBands - 1);
    bands[band].addQuad(centre - du - dv, 2.0f * du, 2.0f * dv);
  }
  for (MeshBuilder& band : bands) addMeshInstance(scene, std::move(band).build());

  View view = standard;
  fitDepthRange(view.camera, scene.bounds(), 0.5f);
  scene.views.push_back(view);
  return scene;
}

}  // namespace deepimage::procedural
