// The fence scene of thesis section 8.6 (Fig 8.1, 8.12, Table 8.1): a chain-link fence close
// to the camera with the Stanford dragon behind it, the case that shows partial occlusion in
// depth of field (the whole dragon becomes visible through the defocused fence). The fence is
// one quad with a repeating wire texture whose holes have alpha 0; those fragments are still
// captured, they just add nothing when composited.
#include <algorithm>
#include <cmath>

#include "scene/procedural/MeshBuilder.h"
#include "scene/procedural/ProceduralScenes.h"

namespace deepimage::procedural {

namespace {

constexpr int kTextureSize = 128;         // one diamond cell, repeated
constexpr float kCellSize = 0.12f;        // world units per cell; the dragon is 2 long
constexpr float kWireHalfWidth = 0.045f;  // in cell units
constexpr float kFenceZ = 1.3f;
constexpr float kFenceWidth = 12.0f;
constexpr float kFenceHeight = 6.0f;

// Distance from (u, v) to the nearest of the lines u - v = k, or u + v = k with `sum`.
float diagonalDistance(float u, float v, bool sum) {
  const float s = sum ? u + v : u - v;
  return std::fabs(s - std::round(s)) * 0.70710678f;
}

Texture makeChainLinkTexture() {
  std::vector<uint8_t> rgba(static_cast<size_t>(kTextureSize) * kTextureSize * 4);
  for (int y = 0; y < kTextureSize; ++y) {
    for (int x = 0; x < kTextureSize; ++x) {
      const float u = (static_cast<float>(x) + 0.5f) / kTextureSize;
      const float v = (static_cast<float>(y) + 0.5f) / kTextureSize;
      const float d1 = diagonalDistance(u, v, false);
      const float d2 = diagonalDistance(u, v, true);
      // The wire that lies on top alternates between the two diagonals (a woven look).
      const bool firstOnTop = (u < 0.5f) == (v < 0.5f);
      const float d = std::min(d1, d2);
      const float onTop = firstOnTop ? d1 : d2;
      // Round wire: bright along its middle, darker at the edges, a shadow at the crossing.
      const float across = std::clamp(1.0f - d / kWireHalfWidth, 0.0f, 1.0f);
      float shade = 0.45f + 0.5f * std::sqrt(across);
      if (onTop > d + 1e-6f && std::max(d1, d2) < 1.6f * kWireHalfWidth) shade *= 0.7f;
      // One texel of soft edge so the mip chain keeps thin wires visible.
      const float coverage = std::clamp((kWireHalfWidth - d) * kTextureSize + 0.5f, 0.0f, 1.0f);
      uint8_t* p = &rgba[(static_cast<size_t>(y) * kTextureSize + x) * 4];
      p[0] = static_cast<uint8_t>(std::lround(255.0f * shade * 0.92f));
      p[1] = static_cast<uint8_t>(std::lround(255.0f * shade * 0.95f));
      p[2] = static_cast<uint8_t>(std::lround(255.0f * shade));
      p[3] = static_cast<uint8_t>(std::lround(255.0f * coverage));
    }
  }
  return Texture("chain-link", kTextureSize, kTextureSize, std::move(rgba));
}

}  // namespace

Scene makeFence(const DataPaths& data) {
  // The dragon first: a missing data set fails here with the path in the message.
  Scene scene = loadStandingMesh(data.require("stanford-dragon/dragon_vrip.ply"), 2.0f,
                                 {0.35f, 0.75f, 0.45f}, 0.6f);
  scene.name = "fence";
  setStandardLook(scene);
  scene.views.clear();
  const auto [dragonLo, dragonHi] = scene.bounds();
  const glm::vec3 dragonCentre = 0.5f * (dragonLo + dragonHi);

  const auto texture = static_cast<int32_t>(scene.textures.size());
  scene.textures.push_back(makeChainLinkTexture());
  const uint32_t material = addMaterial(scene, "fence", glm::vec3(0.85f), 0.9f, texture);
  MeshBuilder fence("fence", material);
  fence.addQuad({-0.5f * kFenceWidth, -1.0f, kFenceZ}, {kFenceWidth, 0.0f, 0.0f},
                {0.0f, kFenceHeight, 0.0f}, {kFenceWidth / kCellSize, kFenceHeight / kCellSize});
  addMeshInstance(scene, std::move(fence).build());

  // Looking at the dragon through the fence, which fills the frame.
  View view = perspectiveView("default", dragonCentre + glm::vec3(0.25f, 0.3f, 4.0f), dragonCentre,
                              40.0f, 0.1f, 10.0f);
  fitDepthRange(view.camera, scene.bounds(), 0.1f);
  // Depth of field focused on the dragon: the fence blurs away in front of it (thesis Fig 8.1).
  view.dof = DofSetting{.apertureDiameter = 0.08f,
                        .focusDistance = glm::length(view.camera.target - view.camera.eye)};
  scene.views.push_back(view);
  return scene;
}

}  // namespace deepimage::procedural
