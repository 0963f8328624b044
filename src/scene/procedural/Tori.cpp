// The union of three tori, thesis section 7.7 (Fig 7.18(a)): simple geometry with overhangs and
// sharp creases where the surfaces cut through each other, used for fragment connectivity and
// deep image sampling. The tori share a centre and have mutually perpendicular axes, so each
// passes through the other two; the meshes simply overlap (every surface is kept, as a
// transparent render shows them all).
#include "scene/procedural/MeshBuilder.h"
#include "scene/procedural/ProceduralScenes.h"

namespace deepimage::procedural {

namespace {

constexpr float kMajorRadius = 1.0f;
constexpr float kMinorRadius = 0.3f;
constexpr int kMajorSegments = 160;
constexpr int kMinorSegments = 48;

}  // namespace

Scene makeTori(const DataPaths& /*data*/) {
  Scene scene;
  scene.name = "tori";
  setStandardLook(scene);
  const glm::vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const glm::vec3 colours[3] = {{0.9f, 0.3f, 0.25f}, {0.3f, 0.8f, 0.35f}, {0.3f, 0.45f, 0.95f}};
  const char* names[3] = {"torus-x", "torus-y", "torus-z"};
  for (int i = 0; i < 3; ++i) {
    const uint32_t material = addMaterial(scene, names[i], colours[i], 0.5f);
    MeshBuilder builder(names[i], material);
    // Slightly different radii keep the three tubes from meeting in coincident surfaces.
    const float scale = 1.0f - 0.06f * static_cast<float>(i);
    builder.addTorus(glm::vec3(0.0f), axes[i], kMajorRadius * scale, kMinorRadius, kMajorSegments,
                     kMinorSegments);
    addMeshInstance(scene, std::move(builder).build());
  }
  const auto bounds = scene.bounds();
  View standard = perspectiveView("default", {2.6f, 2.0f, 3.4f}, {0, 0, 0}, 45.0f, 1, 2);
  View front = perspectiveView("front", {0.0f, 0.0f, 4.6f}, {0, 0, 0}, 45.0f, 1, 2);
  View top =
      perspectiveView("top", {0.0f, 4.6f, 0.01f}, {0, 0, 0}, 45.0f, 1, 2, glm::vec3(0, 0, -1));
  for (View* view : {&standard, &front, &top}) {
    fitDepthRange(view->camera, bounds, 0.05f);
    scene.views.push_back(*view);
  }
  return scene;
}

}  // namespace deepimage::procedural
