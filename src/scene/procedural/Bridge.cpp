// The bridge of thesis ch. 8 (Fig 8.12, Table 8.1), our stand-in: a road deck receding far into
// the night with lamp posts on both sides, the lamps' heads HDR emissive (Material::emission),
// glass panels in the railings (half transparent), so that defocused lamps make bright discs of
// bokeh through and beside semi-transparent surfaces. Procedural: no data needed.
#include <cmath>

#include "scene/procedural/MeshBuilder.h"
#include "scene/procedural/ProceduralScenes.h"

namespace deepimage::procedural {

namespace {

constexpr float kDeckHalfWidth = 5.0f;
constexpr float kLength = 240.0f;      // metres of deck ahead of the camera
constexpr float kLampSpacing = 12.0f;  // between posts on one side
constexpr float kLampHeight = 5.0f;
constexpr float kLampEmission = 40.0f;  // the heads' light: 40 times their colour, linear

}  // namespace

Scene makeBridge(const DataPaths&) {
  Scene scene;
  scene.name = "bridge";
  setStandardLook(scene);
  scene.light.color = glm::vec3(0.25f);  // a dim night
  scene.light.ambient = glm::vec3(0.2f);
  scene.background = glm::vec4(0.004f, 0.005f, 0.012f, 1.0f);  // night sky, linear

  const uint32_t road = addMaterial(scene, "road", glm::vec3(0.32f, 0.32f, 0.34f), 1.0f);
  const uint32_t steel = addMaterial(scene, "steel", glm::vec3(0.55f, 0.57f, 0.6f), 1.0f);
  const uint32_t glass = addMaterial(scene, "glass", glm::vec3(0.55f, 0.7f, 0.8f), 0.35f);
  const uint32_t lamp = addMaterial(scene, "lamp", glm::vec3(1.0f, 0.85f, 0.55f), 1.0f);
  scene.materials[lamp].emission = kLampEmission;
  const uint32_t cable = addMaterial(scene, "cable", glm::vec3(0.7f, 0.3f, 0.2f), 1.0f);

  MeshBuilder deck("deck", road);
  deck.addGrid({-kDeckHalfWidth, 0.0f, 10.0f}, {2.0f * kDeckHalfWidth, 0.0f, 0.0f},
               {0.0f, 0.0f, -(kLength + 10.0f)}, 1, 50);
  addMeshInstance(scene, std::move(deck).build());

  MeshBuilder rails("rails", steel), panels("panels", glass), heads("heads", lamp);
  MeshBuilder cables("cables", cable);
  for (const float side : {-1.0f, 1.0f}) {
    const float x = side * kDeckHalfWidth;
    // A hand rail and a kerb the whole length, glass panels between them.
    rails.addBeam({x, 1.1f, 10.0f}, {x, 1.1f, -kLength}, 0.08f, 0.08f);
    rails.addBeam({x, 0.1f, 10.0f}, {x, 0.1f, -kLength}, 0.2f, 0.2f);
    panels.addGrid({x, 0.2f, 10.0f}, {0.0f, 0.0f, -(kLength + 10.0f)}, {0.0f, 0.85f, 0.0f}, 60, 1);
    for (float z = 4.0f; z > -kLength; z -= kLampSpacing) {
      // Staggered sides, so the two rows of lamps do not line up.
      const float zz = z - (side > 0.0f ? 0.5f * kLampSpacing : 0.0f);
      const glm::vec3 foot(x + side * 0.3f, 0.0f, zz);
      const glm::vec3 top = foot + glm::vec3(0.0f, kLampHeight, 0.0f);
      const glm::vec3 arm = top + glm::vec3(-side * 1.2f, 0.0f, 0.0f);
      rails.addCylinder(foot, top, 0.09f, 8, false);
      rails.addCylinder(top, arm, 0.05f, 6, false);
      heads.addSphere(arm - glm::vec3(0.0f, 0.2f, 0.0f), 0.3f, 12, 8);
    }
    // Suspension cables sagging between towers every 60 m, seen through the glass.
    for (float z = 0.0f; z > -kLength; z -= 60.0f) {
      std::vector<glm::vec3> path;
      for (int i = 0; i <= 16; ++i) {
        const float t = float(i) / 16.0f;
        const float sag = 4.0f * t * (1.0f - t);
        path.push_back({x + side * 0.6f, 14.0f - 11.0f * sag, z - 60.0f * t});
      }
      cables.addTube(path, 0.08f, 6, false);
      rails.addBox({x + side * 0.6f - 0.4f, 0.0f, z - 0.4f},
                   {x + side * 0.6f + 0.4f, 15.0f, z + 0.4f});
    }
  }
  addMeshInstance(scene, std::move(rails).build());
  addMeshInstance(scene, std::move(panels).build());
  addMeshInstance(scene, std::move(heads).build());
  addMeshInstance(scene, std::move(cables).build());

  // Standing on the deck looking down it. "default": focused 12 m away, by the second lamp on the
  // right, the near glass and the far lamps blurred (CoC radius 14.5 px at infinity at 1080p);
  // "far": focused 80 m away, the near lamps wide discs.
  const glm::vec3 eye(-1.5f, 1.7f, 8.0f);
  View view = perspectiveView("default", eye, glm::vec3(-0.5f, 2.6f, -40.0f), 50.0f, 0.2f, 300.0f);
  fitDepthRange(view.camera, scene.bounds(), 0.2f);
  view.dof = DofSetting{.apertureDiameter = 0.3f, .focusDistance = 12.0f};
  scene.views.push_back(view);
  View far = view;
  far.name = "far";
  far.dof = DofSetting{.apertureDiameter = 0.3f, .focusDistance = 80.0f};
  scene.views.push_back(far);
  return scene;
}

}  // namespace deepimage::procedural
