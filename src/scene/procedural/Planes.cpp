// The stack of 128 textured planes of thesis sections 5.4 and 6.4 (Fig 5.3(h, i), Fig 6.3(a),
// Tables 5.2 and 6.1): peak depth complexity 128 and about 40M fragments at 1920x1080 in both
// views. The planes are submitted nearest-first as seen from view "fwd", so fragments arrive
// already sorted there and reverse sorted in view "rev" (the best and worst case for insertion
// sort). The camera is orthographic so both views see exactly the same coverage.
#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "scene/procedural/MeshBuilder.h"
#include "scene/procedural/ProceduralScenes.h"

namespace deepimage::procedural {

namespace {

constexpr int kPlanes = 128;
constexpr float kSpacing = 0.05f;
constexpr float kViewHeight = 2.0f;  // orthographic; the frame is 3.56 x 2 at 16:9
constexpr int kTextureSize = 256;

float smoothstep(float edge0, float edge1, float x) {
  const float t = glm::clamp((x - edge0) / (edge1 - edge0), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}

// A checkerboard of discs with a solid border; alpha varies from 0.2 to 1 so the resolve
// composites genuinely different opacities.
Texture makePlaneTexture() {
  std::vector<uint8_t> rgba(static_cast<size_t>(kTextureSize) * kTextureSize * 4);
  constexpr int kCell = 32;
  for (int y = 0; y < kTextureSize; ++y) {
    for (int x = 0; x < kTextureSize; ++x) {
      const bool light = ((x / kCell) + (y / kCell)) % 2 == 0;
      const float cx = (static_cast<float>(x % kCell) + 0.5f) / kCell - 0.5f;
      const float cy = (static_cast<float>(y % kCell) + 0.5f) / kCell - 0.5f;
      const float disc = 1.0f - smoothstep(0.28f, 0.32f, std::sqrt(cx * cx + cy * cy));
      glm::vec4 c =
          light ? glm::vec4(0.92f, 0.92f, 0.92f, 0.5f) : glm::vec4(0.5f, 0.5f, 0.6f, 0.2f);
      c = glm::mix(c, glm::vec4(1.0f, 0.8f, 0.35f, 0.85f), disc);
      const int edge = std::min({x, y, kTextureSize - 1 - x, kTextureSize - 1 - y});
      if (edge < 6) c = glm::vec4(0.1f, 0.1f, 0.1f, 1.0f);
      uint8_t* p = &rgba[(static_cast<size_t>(y) * kTextureSize + x) * 4];
      for (int k = 0; k < 4; ++k) p[k] = static_cast<uint8_t>(std::lround(255.0f * c[k]));
    }
  }
  return Texture("planes-pattern", kTextureSize, kTextureSize, std::move(rgba));
}

}  // namespace

Scene makePlanes(const DataPaths& /*data*/) {
  Scene scene;
  scene.name = "planes";
  setStandardLook(scene);
  scene.textures.push_back(makePlaneTexture());

  MeshBuilder quad("plane", 0);
  quad.addQuad({-0.5f, -0.5f, 0.0f}, {1.0f, 0.0f, 0.0f}, {0.0f, 1.0f, 0.0f});
  const uint32_t mesh = addMesh(scene, std::move(quad).build());
  for (int i = 0; i < kPlanes; ++i) {
    const uint32_t material =
        addMaterial(scene, "plane" + std::to_string(i), paletteColour(i, 0.5f, 1.0f), 0.5f, 0);
    // Staggered sizes and offsets: each plane covers about a sixth of the frame, and all of
    // them overlap around the centre, where the depth complexity peaks at 128.
    const float phase = 6.28318530718f * std::fmod(0.61803398875f * static_cast<float>(i), 1.0f);
    const float size = 0.8f + 0.45f * (0.5f + 0.5f * std::sin(2.3f * static_cast<float>(i)));
    const float width = 1.31f * size, height = 0.76f * size;
    const glm::vec3 offset(0.3f * width * std::cos(phase), 0.3f * height * std::sin(phase),
                           -kSpacing * static_cast<float>(i));
    const glm::mat4 transform =
        glm::scale(glm::translate(glm::mat4(1.0f), offset), glm::vec3(width, height, 1.0f));
    addInstance(scene, mesh, transform, material);
  }

  const auto bounds = scene.bounds();
  const float front = bounds.second.z + 1.0f;
  const float back = bounds.first.z - 1.0f;
  // "fwd" looks down -z from in front of plane 0: submission order is front to back.
  View fwd = orthographicView("fwd", {0.0f, 0.0f, front}, {0.0f, 0.0f, 0.0f}, kViewHeight, 1, 2);
  View rev = orthographicView("rev", {0.0f, 0.0f, back}, {0.0f, 0.0f, 0.0f}, kViewHeight, 1, 2);
  for (View* view : {&fwd, &rev}) {
    fitDepthRange(view->camera, bounds, 0.1f);
    scene.views.push_back(*view);
  }
  return scene;
}

}  // namespace deepimage::procedural
