// The ship in a bottle, thesis section 7.7 (Fig 7.18(c)): "designed to be particularly
// challenging with both transparency and small intricate parts". A glass bottle with an inner
// and an outer wall lies on its side around a three-masted ship whose masts, yards and rigging
// are thin cylinders and whose sails are single thin sheets: surfaces a pixel or less across
// and surfaces seen edge-on, where deep image connectivity is weakest.
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <utility>

#include "scene/procedural/MeshBuilder.h"
#include "scene/procedural/ProceduralScenes.h"

namespace deepimage::procedural {

namespace {

constexpr float kBottleRadius = 0.5f;
constexpr float kGlassThickness = 0.015f;
constexpr float kBodyStart = -1.2f;  // the bottom of the bottle, along x
constexpr float kBodyEnd = 0.55f;    // where the shoulder begins
constexpr float kShoulderEnd = 0.85f;
constexpr float kNeckRadius = 0.15f;
constexpr float kNeckEnd = 1.25f;
constexpr int kSides = 128;

constexpr float kDeckY = -0.18f;  // the ship sits low in the bottle, on a putty sea
constexpr float kHullLength = 1.3f;
constexpr float kHullBeam = 0.28f;
constexpr float kHullDepth = 0.14f;

// The glass walls, as seen from inside point inwards: flip a wall built with outward normals.
void turnInside(Mesh& mesh, size_t firstVertex, size_t firstIndex) {
  for (size_t v = firstVertex; v < mesh.normals.size(); ++v) mesh.normals[v] = -mesh.normals[v];
  for (size_t i = firstIndex; i + 2 < mesh.indices.size(); i += 3)
    std::swap(mesh.indices[i + 1], mesh.indices[i + 2]);
}

// One wall of the bottle (body, conical shoulder, neck, flat bottom) at radial offset `inset`.
void addBottleWall(MeshBuilder& b, float inset) {
  const glm::vec3 x(1, 0, 0);
  const float r = kBottleRadius - inset, neck = kNeckRadius - inset;
  b.addFrustum(x * kBodyStart, x * kBodyEnd, r, r, kSides, false);
  b.addFrustum(x * kBodyEnd, x * kShoulderEnd, r, neck, kSides, false);
  b.addFrustum(x * kShoulderEnd, x * kNeckEnd, neck, neck, kSides / 2, false);
  b.addAnnulus(x * (kBodyStart + inset), -x, 0.0f, r, kSides);
}

Mesh makeBottle(uint32_t glass) {
  MeshBuilder b("bottle", glass);
  addBottleWall(b, 0.0f);
  const size_t innerVertex = b.vertexCount(), innerIndex = b.mesh().indices.size();
  addBottleWall(b, kGlassThickness);
  turnInside(b.mesh(), innerVertex, innerIndex);
  // The lip at the mouth.
  b.addTorus(glm::vec3(kNeckEnd, 0, 0), glm::vec3(1, 0, 0), kNeckRadius, 0.02f, 48, 12);
  return std::move(b).build();
}

// The hull: the lower half of an ellipsoid, stretched along x, with a flat deck on top.
Mesh makeHull(uint32_t wood) {
  MeshBuilder bowl("hull", wood);
  bowl.addEllipsoidCap(glm::vec3(0), glm::vec3(0, -1, 0), 1.0f, 1.0f, 1.5707963f, 96, 24);
  MeshBuilder hull("hull", wood);
  const glm::mat4 shape = glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(0, kDeckY, 0)),
                                     glm::vec3(0.5f * kHullLength, kHullDepth, 0.5f * kHullBeam));
  hull.append(bowl.mesh(), shape);
  // Deck, a little below the rim; the stern cabin and the bowsprit.
  hull.addBox(glm::vec3(-0.5f * kHullLength * 0.9f, kDeckY - 0.01f, -0.4f * kHullBeam),
              glm::vec3(0.5f * kHullLength * 0.9f, kDeckY + 0.005f, 0.4f * kHullBeam));
  hull.addBox(glm::vec3(-0.6f, kDeckY, -0.1f), glm::vec3(-0.42f, kDeckY + 0.07f, 0.1f));
  hull.addCylinder(glm::vec3(0.6f, kDeckY + 0.01f, 0), glm::vec3(0.9f, kDeckY + 0.09f, 0), 0.01f, 8,
                   true);
  return std::move(hull).build();
}

// Yards and sails turn 30 degrees about the masts, so neither view sees them only edge-on.
glm::vec3 braced(glm::vec3 v) {
  constexpr float kBrace = 0.5235988f;
  const float c = std::cos(kBrace), s = std::sin(kBrace);
  return {c * v.x + s * v.z, v.y, -s * v.x + c * v.z};
}

// Half the length of a yard at fraction f of its mast's height: shorter aloft.
float yardHalf(float f) {
  return 0.2f * (1.15f - f);
}

struct Mast {
  float x;
  float height;  // above the deck
};
constexpr Mast kMasts[3] = {{-0.33f, 0.46f}, {0.02f, 0.56f}, {0.34f, 0.44f}};

// Masts and yards (thin cylinders) and the rigging: stays along the ship, shrouds to the sides.
Mesh makeSpars(uint32_t spar) {
  MeshBuilder b("spars", spar);
  const float rail = 0.5f * kHullBeam * 0.95f;
  for (const Mast& m : kMasts) {
    const glm::vec3 foot(m.x, kDeckY, 0), top(m.x, kDeckY + m.height, 0);
    b.addCylinder(foot, top, 0.012f, 10, true);
    for (float f : {0.45f, 0.8f}) {  // two yards per mast, braced like the sails
      const float y = kDeckY + m.height * f;
      const glm::vec3 half = braced(glm::vec3(0, 0, yardHalf(f)));
      b.addCylinder(glm::vec3(m.x, y, 0) - half, glm::vec3(m.x, y, 0) + half, 0.006f, 8, true);
    }
  }
  const float ropeRadius = 0.0025f;
  auto rope = [&](glm::vec3 a, glm::vec3 c) { b.addCylinder(a, c, ropeRadius, 6, false); };
  for (size_t i = 0; i < 3; ++i) {
    const Mast& m = kMasts[i];
    const glm::vec3 top(m.x, kDeckY + m.height, 0);
    for (float side : {-1.0f, 1.0f}) {
      for (float dx : {-0.06f, 0.0f, 0.06f}) rope(top, glm::vec3(m.x + dx, kDeckY, side * rail));
      // Ratlines: short ropes across the outer shrouds, the finest detail in the scene.
      for (int r = 1; r <= 8; ++r) {
        const float f = float(r) / 10.0f;
        const glm::vec3 a = glm::mix(glm::vec3(m.x - 0.06f, kDeckY, side * rail), top, f);
        const glm::vec3 c = glm::mix(glm::vec3(m.x + 0.06f, kDeckY, side * rail), top, f);
        rope(a, c);
      }
    }
    // Stays: each masthead to the next mast's foot forward, the foremast to the bowsprit.
    const glm::vec3 ahead = i + 1 < 3 ? glm::vec3(kMasts[i + 1].x, kDeckY + 0.02f, 0)
                                      : glm::vec3(0.88f, kDeckY + 0.09f, 0);
    rope(top, ahead);
  }
  rope(glm::vec3(kMasts[0].x, kDeckY + kMasts[0].height, 0), glm::vec3(-0.62f, kDeckY + 0.05f, 0));
  return std::move(b).build();
}

// The sails: one sheet below each yard, bellied forward, braced round with the yards.
Mesh makeSails(uint32_t canvas) {
  MeshBuilder b("sails", canvas);
  constexpr float kPi = 3.14159265f;
  for (const Mast& m : kMasts) {
    for (auto [lo, hi] : {std::pair{0.12f, 0.45f}, std::pair{0.48f, 0.8f}}) {
      const float y0 = kDeckY + m.height * lo, y1 = kDeckY + m.height * hi;
      const float half = yardHalf(hi);
      const size_t first = b.vertexCount();
      // Built square across the ship (z) ahead of the mast, then bellied and braced.
      b.addGrid(glm::vec3(0.015f, y0, -half), glm::vec3(0, 0, 2 * half), glm::vec3(0, y1 - y0, 0),
                12, 8);
      Mesh& mesh = b.mesh();
      for (size_t v = first; v < mesh.positions.size(); ++v) {
        glm::vec3 p = mesh.positions[v];
        const float s = (p.z + half) / (2 * half), t = (p.y - y0) / (y1 - y0);
        p.x += 0.04f * std::sin(kPi * s) * std::sin(kPi * t);
        const glm::vec3 n(1.0f, -0.04f * kPi * std::cos(kPi * t) / (y1 - y0),
                          -0.04f * kPi * std::cos(kPi * s) / (2 * half));
        mesh.positions[v] = glm::vec3(m.x, 0, 0) + braced(p);
        mesh.normals[v] = glm::normalize(braced(n));
      }
    }
  }
  return std::move(b).build();
}

}  // namespace

Scene makeShipInBottle(const DataPaths& /*data*/) {
  Scene scene;
  scene.name = "ship";
  setStandardLook(scene);
  // Everything a little transparent, as in every library scene, the glass most of all.
  const uint32_t glass = addMaterial(scene, "glass", {0.75f, 0.9f, 0.85f}, 0.25f);
  const uint32_t wood = addMaterial(scene, "hull", {0.45f, 0.26f, 0.12f}, 0.9f);
  const uint32_t spar = addMaterial(scene, "spars", {0.25f, 0.16f, 0.08f}, 0.9f);
  const uint32_t canvas = addMaterial(scene, "sails", {0.93f, 0.9f, 0.8f}, 0.75f);
  const uint32_t putty = addMaterial(scene, "sea", {0.15f, 0.35f, 0.6f}, 0.8f);
  const uint32_t cork = addMaterial(scene, "cork", {0.7f, 0.55f, 0.35f}, 0.9f);
  addMeshInstance(scene, makeHull(wood));
  addMeshInstance(scene, makeSpars(spar));
  addMeshInstance(scene, makeSails(canvas));
  {
    // The putty sea: a flattened half-ellipsoid on the bottle's floor.
    MeshBuilder sea("sea", putty);
    MeshBuilder dome("sea", putty);
    dome.addEllipsoidCap(glm::vec3(0), glm::vec3(0, 1, 0), 1.0f, 1.0f, 1.5707963f, 96, 16);
    // Flat side down, inside the glass: 0.46 from the axis at its widest.
    sea.append(dome.mesh(),
               glm::scale(glm::translate(glm::mat4(1.0f), glm::vec3(-0.275f, -0.38f, 0)),
                          glm::vec3(0.775f, 0.16f, 0.26f)));
    addMeshInstance(scene, std::move(sea).build());
  }
  {
    MeshBuilder c("cork", cork);
    c.addCylinder(glm::vec3(kNeckEnd - 0.12f, 0, 0), glm::vec3(kNeckEnd + 0.06f, 0, 0),
                  kNeckRadius - kGlassThickness, 24, true);
    addMeshInstance(scene, std::move(c).build());
  }
  addMeshInstance(scene, makeBottle(glass));  // last: the ship is drawn before its glass

  const auto bounds = scene.bounds();
  View standard = perspectiveView("default", {0.9f, 0.9f, 2.6f}, {0.0f, -0.05f, 0}, 45.0f, 1, 2);
  // The thesis captures deep images orthographically (Fig 7.3): side on, the whole bottle.
  View side = orthographicView("side", {0.0f, 0.0f, 3.0f}, {0, 0, 0}, 1.45f, 1, 2);
  View bow = perspectiveView("bow", {2.6f, 0.35f, 0.9f}, {0.0f, -0.05f, 0}, 40.0f, 1, 2);
  for (View* view : {&standard, &side, &bow}) {
    fitDepthRange(view->camera, bounds, 0.05f);
    scene.views.push_back(*view);
  }
  return scene;
}

}  // namespace deepimage::procedural
