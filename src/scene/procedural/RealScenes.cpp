// The thesis's real meshes, read from the data directory: the Crytek Sponza atrium (Fig 1.1,
// 3.8, 5.3(d, e); Tables 3.1, 4.2, 5.2, 6.1), the Stanford dragon (Fig 3.7, 7.18(b)) and the
// Stanford bunny. Each is placed in a metre-scale, y-up frame and made transparent, as the
// thesis renders whole scenes with alpha.
#include <algorithm>
#include <glm/gtc/matrix_transform.hpp>

#include "deepimage/SceneLoader.h"
#include "scene/procedural/MeshBuilder.h"
#include "scene/procedural/ProceduralScenes.h"

namespace deepimage::procedural {

namespace {

// The data set's Sponza is a Maya re-export of Crytek's: uniformly scaled by about 1/20 and
// turned so its long axis is z. Scaling by 0.2 gives metres (the atrium is then 37 m long and
// 15.6 m high) and a quarter turn about y puts the long axis back on x. The ground floor lies
// at y = -0.1253 in the file.
constexpr float kSponzaToMetres = 0.2f;
constexpr float kSponzaFloorY = -0.1253f;
constexpr float kAtriumOpacity = 0.5f;

void transformInstances(Scene& scene, const glm::mat4& transform) {
  for (Instance& instance : scene.instances) instance.transform = transform * instance.transform;
}

}  // namespace

Scene loadStandingMesh(const std::filesystem::path& path, float size, const glm::vec3& colour,
                       float opacity) {
  Scene scene = loadMeshFile(path);
  const auto [lo, hi] = scene.bounds();
  const glm::vec3 extent = hi - lo;
  const float largest = std::max({extent.x, extent.y, extent.z, 1e-6f});
  const float scale = size / largest;
  const glm::vec3 anchor(0.5f * (lo.x + hi.x), lo.y, 0.5f * (lo.z + hi.z));
  transformInstances(scene, glm::translate(glm::scale(glm::mat4(1.0f), glm::vec3(scale)), -anchor));
  if (scene.materials.empty()) scene.materials.emplace_back();
  for (Material& material : scene.materials) {
    material.baseColor = glm::vec4(colour, 1.0f);
    material.opacity = opacity;
  }
  return scene;
}

Scene makeAtrium(const DataPaths& data) {
  Scene scene = loadMeshFile(data.require("crytek-sponza-partial/sponza.obj"));
  scene.name = "atrium";
  setStandardLook(scene);
  transformInstances(scene,
                     glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(0, 1, 0)) *
                         glm::scale(glm::mat4(1.0f), glm::vec3(kSponzaToMetres)) *
                         glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, -kSponzaFloorY, 0.0f)));
  // Centre the plan on the origin, the views below are given relative to it.
  const auto [lo, hi] = scene.bounds();
  transformInstances(scene, glm::translate(glm::mat4(1.0f), glm::vec3(-0.5f * (lo.x + hi.x), 0.0f,
                                                                      -0.5f * (lo.z + hi.z))));
  // Keep the textures and their alpha (the chains, the cut-out details); halve the opacity.
  for (Material& material : scene.materials) material.opacity *= kAtriumOpacity;
  // Sunlight down into the open courtyard.
  scene.light.direction = glm::normalize(glm::vec3(0.25f, -1.0f, 0.35f));

  scene.views.clear();
  const auto bounds = scene.bounds();
  // v1: the classic view on the ground floor from the lion end, down the length of the
  // courtyard between the colonnades (the deeper view, peak 45 in the thesis).
  scene.views.push_back(
      perspectiveView("v1", {-12.3f, 1.7f, 0.0f}, {10.0f, 4.0f, 0.0f}, 60.0f, 0.1f, 45.0f));
  // v2: from the first-floor gallery across the courtyard and down (peak 27 in the thesis).
  scene.views.push_back(
      perspectiveView("v2", {6.0f, 6.0f, 4.5f}, {-4.0f, 2.5f, -2.5f}, 60.0f, 0.1f, 45.0f));
  for (View& view : scene.views) fitDepthRange(view.camera, bounds, 0.1f);
  // Depth of field (ThinLens.h): v1 focuses on the far colonnade's middle, so the near columns
  // blur in front and the lion end behind; v2 on the courtyard floor below the gallery.
  scene.views[0].dof = DofSetting{.apertureDiameter = 0.2f, .focusDistance = 9.0f};
  scene.views[1].dof = DofSetting{.apertureDiameter = 0.15f, .focusDistance = 7.0f};
  return scene;
}

namespace {

// A scanned mesh stood on the ground in the standard look, one view from `eye` (relative to the
// mesh's centre) looking at that centre.
Scene standingMeshScene(const std::filesystem::path& path, const char* name, glm::vec3 colour,
                        glm::vec3 eye) {
  Scene scene = loadStandingMesh(path, 2.0f, colour, 0.5f);
  scene.name = name;
  setStandardLook(scene);
  scene.views.clear();
  const auto bounds = scene.bounds();
  const glm::vec3 centre = 0.5f * (bounds.first + bounds.second);
  View view = perspectiveView("default", centre + eye, centre, 45.0f, 0.1f, 10.0f);
  fitDepthRange(view.camera, bounds, 0.05f);
  scene.views.push_back(view);
  return scene;
}

}  // namespace

Scene makeDragon(const DataPaths& data) {
  return standingMeshScene(data.require("stanford-dragon/dragon_vrip.ply"), "dragon",
                           {0.35f, 0.75f, 0.45f}, {0.7f, 0.6f, 2.05f});
}

Scene makeBunny(const DataPaths& data) {
  return standingMeshScene(data.require("stanford-bunny/bunny.obj"), "bunny", {0.85f, 0.7f, 0.5f},
                           {0.6f, 0.7f, 3.0f});
}

}  // namespace deepimage::procedural
