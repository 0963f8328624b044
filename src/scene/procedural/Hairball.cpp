// The hairball of thesis section 5.4 (Fig 5.3(f, g), Table 5.2): a ball filled with thin curly
// strands, deep across the whole ball (thesis: peak ~200 and 82-113M fragments at 1920x1080;
// here peak ~230 and ~111M in both views, from 1.44M triangles). Like a mesh written by a
// modelling package, the strands are stored in spatial order (sorted by depth along -z), so
// view "fwd" receives fragments nearly front to back and view "rev", looking the other way,
// nearly back to front. One mesh keeps that order; the strands' colours come from a small
// palette texture indexed by their uvs. The views stand at the ball rather than inside it, so
// no strand passes through the near plane.
#include <algorithm>
#include <numeric>

#include "scene/procedural/MeshBuilder.h"
#include "scene/procedural/ProceduralScenes.h"
#include "scene/procedural/Random.h"

namespace deepimage::procedural {

namespace {

constexpr uint64_t kSeed = 0x4A1B0A11ull;
constexpr int kStrands = 4000;
constexpr int kSegments = 60;       // per strand
constexpr float kStep = 0.05f;      // segment length; a strand is 3 units long
constexpr float kRadius = 0.008f;   // tube radius; the ball's radius is 1
constexpr float kCurvature = 5.0f;  // radians per unit length: curly, not straight
constexpr int kSides = 3;
constexpr float kViewDistance = 1.6f;
constexpr int kPaletteColours = 8;
constexpr int kPaletteTexels = 8;  // texels per colour, so filtering never mixes colours

Texture makePalette() {
  const int width = kPaletteColours * kPaletteTexels;
  const int height = 2;
  std::vector<uint8_t> rgba(static_cast<size_t>(width) * height * 4);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const glm::vec3 c = paletteColour(x / kPaletteTexels, 0.55f, 0.95f);
      uint8_t* p = &rgba[(static_cast<size_t>(y) * width + x) * 4];
      for (int k = 0; k < 3; ++k) p[k] = static_cast<uint8_t>(255.0f * c[k] + 0.5f);
      p[3] = 255;
    }
  }
  return Texture("hairball-palette", width, height, std::move(rgba));
}

std::vector<glm::vec3> makeStrand(Random& rng) {
  std::vector<glm::vec3> path;
  path.reserve(kSegments + 1);
  glm::vec3 p = 0.92f * rng.inUnitBall();
  glm::vec3 dir = rng.unitVector();
  glm::vec3 bend = glm::normalize(glm::cross(dir, rng.unitVector()));
  path.push_back(p);
  for (int s = 0; s < kSegments; ++s) {
    // The bend direction wanders slowly, so strands curl smoothly rather than jitter.
    bend = bend + 0.6f * rng.unitVector();
    bend = bend - glm::dot(bend, dir) * dir;
    if (glm::dot(bend, bend) < 1e-6f) bend = glm::cross(dir, glm::vec3(0.3f, 0.9f, 0.1f));
    bend = glm::normalize(bend);
    dir = glm::normalize(dir + kCurvature * kStep * bend);
    // Turn back in near the surface of the ball.
    const float r = glm::length(p);
    if (r > 0.9f && glm::dot(dir, p) > 0.0f) dir = glm::normalize(dir - 0.8f * (p / r));
    p += kStep * dir;
    path.push_back(p);
  }
  return path;
}

}  // namespace

Scene makeHairball(const DataPaths& /*data*/) {
  Scene scene;
  scene.name = "hairball";
  setStandardLook(scene);
  scene.textures.push_back(makePalette());
  const uint32_t material = addMaterial(scene, "hair", glm::vec3(1.0f), 0.35f, 0);

  Random rng(kSeed);
  std::vector<std::vector<glm::vec3>> strands(kStrands);
  for (auto& strand : strands) strand = makeStrand(rng);
  std::vector<float> depth(kStrands);
  for (int i = 0; i < kStrands; ++i) {
    float sum = 0.0f;
    for (const glm::vec3& p : strands[i]) sum += p.z;
    depth[i] = sum / static_cast<float>(strands[i].size());
  }
  // Nearest to view "fwd" (at +z) first; ties broken by index for determinism.
  std::vector<int> order(kStrands);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return depth[a] != depth[b] ? depth[a] > depth[b] : a < b; });

  MeshBuilder builder("hair", material);
  builder.reserve(static_cast<size_t>(kStrands) * (kSegments + 1) * (kSides + 1),
                  static_cast<size_t>(kStrands) * kSegments * kSides * 2);
  for (int index : order) {
    const size_t first = builder.vertexCount();
    builder.addTube(strands[index], kRadius, kSides, false);
    // Point the whole strand at one palette colour (centre of its texel run, lower row).
    const int colour = rng.uniformInt(0, kPaletteColours - 1);
    const glm::vec2 uv((static_cast<float>(colour) + 0.5f) / kPaletteColours, 0.25f);
    Mesh& mesh = builder.mesh();
    std::fill(mesh.uvs.begin() + static_cast<std::ptrdiff_t>(first), mesh.uvs.end(), uv);
  }
  addMeshInstance(scene, std::move(builder).build());

  // Both views stand at the ball on the z axis, looking through its centre; the ball fills
  // the frame's height.
  View fwd = perspectiveView("fwd", {0.0f, 0.0f, kViewDistance}, {0.0f, 0.0f, 0.0f}, 60.0f, 1, 2);
  View rev = perspectiveView("rev", {0.0f, 0.0f, -kViewDistance}, {0.0f, 0.0f, 0.0f}, 60.0f, 1, 2);
  const auto bounds = scene.bounds();
  for (View* view : {&fwd, &rev}) {
    fitDepthRange(view->camera, bounds, 0.05f);
    scene.views.push_back(*view);
  }
  return scene;
}

}  // namespace deepimage::procedural
