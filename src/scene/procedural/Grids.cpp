// Layered tessellated grids, the synthetic scene of thesis section 3.4 (Fig 3.10, 3.11): ten
// transparent layers of 20K-triangle grids seen face-on through an orthographic camera, so the
// fragment count is exactly layers x covered pixels and scales with the grid's screen size.
// Every layer is one indexed grid: neighbouring triangles share edges, which tests the
// rasterizer's fill rule (each covered pixel gets exactly one fragment per layer).
#include "scene/procedural/MeshBuilder.h"
#include "scene/procedural/ProceduralScenes.h"

namespace deepimage::procedural {

namespace {

constexpr int kLayers = 10;
constexpr int kCellsX = 100;  // 100 x 100 quads = 20,000 triangles a layer
constexpr int kCellsY = 100;
constexpr float kWidth = 16.0f;  // the default 16:9 frame, so view "fill" covers every pixel
constexpr float kHeight = 9.0f;
constexpr float kSpacing = 1.0f;

}  // namespace

Scene makeGrids(const DataPaths& /*data*/) {
  Scene scene;
  scene.name = "grids";
  setStandardLook(scene);
  for (int layer = 0; layer < kLayers; ++layer) {
    const uint32_t material =
        addMaterial(scene, "grid" + std::to_string(layer), paletteColour(layer), 0.35f);
    MeshBuilder builder("grid" + std::to_string(layer), material);
    const float z = -kSpacing * static_cast<float>(layer);
    builder.addGrid({-0.5f * kWidth, -0.5f * kHeight, z}, {kWidth, 0.0f, 0.0f},
                    {0.0f, kHeight, 0.0f}, kCellsX, kCellsY);
    addMeshInstance(scene, std::move(builder).build());
  }

  const auto bounds = scene.bounds();
  const glm::vec3 centre = 0.5f * (bounds.first + bounds.second);
  const glm::vec3 front(centre.x, centre.y, bounds.second.z + 5.0f);
  // Face-on, the grids exactly filling the frame (Fig 3.11's largest size).
  View fill = orthographicView("fill", front, {centre.x, centre.y, centre.z}, kHeight, 1, 2);
  // Face-on, the grids covering a quarter of the frame.
  View quarter =
      orthographicView("quarter", front, {centre.x, centre.y, centre.z}, 2.0f * kHeight, 1, 2);
  // From the side and above, to show the layering (Fig 3.10).
  const glm::vec3 obliqueDir = glm::normalize(glm::vec3(0.6f, 0.35f, 1.0f));
  View oblique =
      orthographicView("oblique", centre + 20.0f * obliqueDir, centre, 1.7f * kHeight, 1, 2);
  for (View* view : {&fill, &quarter, &oblique}) {
    fitDepthRange(view->camera, bounds, 0.1f);
    scene.views.push_back(*view);
  }
  return scene;
}

}  // namespace deepimage::procedural
