// A procedural stand-in for the UNC power plant, the thesis's deepest scene (sections 4.4 and
// 5.4; Fig 4.4(c), Fig 5.3(a-c); Tables 4.2, 5.2, 5.4, 5.5). The original (12.7M triangles) is
// not redistributable, so this builds an industrial site with the same character: a steel
// boiler house with grating floors, stairs and handrails around a furnace whose walls are
// rows of touching tubes; a turbine hall with roof trusses; precipitators full of parallel
// collecting plates; a stack; a tank farm, pipe racks, scaffolding and a coal conveyor; and
// hundreds of pipe runs with bends and flanges. Over 1M triangles; the depth complexity is
// weighted to the shallow end with very deep streaks where rays graze tube walls, plates and
// gratings, as in the thesis's views: v1 the deepest (peak 424 there), v2 the widest
// (peak 250, most fragments), v3 shallower (peak 118).
#include <algorithm>
#include <array>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "scene/procedural/MeshBuilder.h"
#include "scene/procedural/ProceduralScenes.h"
#include "scene/procedural/Random.h"

namespace deepimage::procedural {

namespace {

constexpr uint64_t kSeed = 0x9017E5A1ull;
constexpr float kPi = 3.14159265359f;

// The boiler house: a steel frame of 9 x 6 bays and 10 levels, metres, centred on the origin.
constexpr float kBayX = 8.0f;
constexpr float kBayZ = 6.0f;
constexpr int kBaysX = 9;
constexpr int kBaysZ = 6;
constexpr int kLevels = 10;
constexpr float kLevelHeight = 6.0f;
constexpr float kHouseX0 = -0.5f * kBayX * kBaysX;   // -36
constexpr float kHouseZ0 = -0.5f * kBayZ * kBaysZ;   // -18
constexpr float kHouseTop = kLevelHeight * kLevels;  // 60

// The furnace: four walls of touching vertical tubes inside the frame's central void.
constexpr float kFurnaceHalfX = 11.0f;
constexpr float kFurnaceHalfZ = 9.0f;
constexpr float kFurnaceBottom = 10.0f;
constexpr float kFurnaceTop = 54.0f;
constexpr float kWallTubeRadius = 0.04f;
constexpr float kWallTubePitch = 0.1f;
// The back pass (convection pass) east of the furnace: tube walls around banks of horizontal
// tubes.
constexpr float kPassX0 = 13.0f;
constexpr float kPassX1 = 19.0f;
constexpr float kPassHalfZ = 8.0f;
constexpr float kPassBottom = 20.0f;

// The turbine hall, south of the boiler house.
constexpr float kHallZ0 = -kHouseZ0;  // 18
constexpr float kHallZ1 = 48.0f;
constexpr float kHallHeight = 32.0f;
constexpr float kOperatingFloor = 9.0f;

struct Region {
  glm::vec3 lo;
  glm::vec3 hi;
};

// An instance transform taking the unit tube (radius 1, from y = 0 to y = 1) onto a to b.
glm::mat4 segmentTransform(const glm::vec3& a, const glm::vec3& b, float radius) {
  const glm::vec3 axis = b - a;
  glm::vec3 t, bt;
  orthonormalBasis(glm::normalize(axis), t, bt);
  glm::mat4 m(1.0f);
  m[0] = glm::vec4(bt * radius, 0.0f);  // (bt, axis, t) is right-handed
  m[1] = glm::vec4(axis, 0.0f);
  m[2] = glm::vec4(t * radius, 0.0f);
  m[3] = glm::vec4(a, 1.0f);
  return m;
}

// An I-section member from a to b: two flanges and a web, `up` across the flanges' faces.
void addIBeam(MeshBuilder& mb, const glm::vec3& a, const glm::vec3& b, float depth, float width,
              const glm::vec3& up) {
  const glm::vec3 axis = b - a;
  const glm::vec3 dir = glm::normalize(axis);
  glm::vec3 upward = up - glm::dot(up, dir) * dir;
  if (glm::dot(upward, upward) < 1e-6f) upward = glm::vec3(1, 0, 0) - dir.x * dir;
  upward = glm::normalize(upward);
  const glm::vec3 side = glm::cross(dir, upward);
  const glm::vec3 mid = 0.5f * (a + b);
  const float flange = 0.08f * depth + 0.01f;
  const float web = 0.06f * width + 0.008f;
  mb.addBox(mid, 0.5f * web * side, (0.5f * depth - flange) * upward, 0.5f * axis);
  for (float s : {1.0f, -1.0f}) {
    mb.addBox(mid + s * (0.5f * depth - 0.5f * flange) * upward, 0.5f * width * side,
              0.5f * flange * upward, 0.5f * axis);
  }
}

class PowerPlantBuilder {
 public:
  explicit PowerPlantBuilder(Scene& scene) : mScene(scene), mRng(kSeed) {}

  void build() {
    makeMaterials();
    makeUnitMeshes();
    addBoilerHouse();
    addFurnace();
    addBackPass();
    addStairTowers();
    addScaffold();
    addTurbineHall();
    addPrecipitatorsAndStack();
    addPipeRackAndTanks();
    addCoalHandling();
    addTransformerYard();
    // The pipework: runs in the boiler house around the furnace, under the turbine hall's
    // operating floor and through the tank farm.
    addPipeRuns({{kHouseX0 + 1.0f, 2.0f, kHouseZ0 + 1.0f},
                 {-kFurnaceHalfX - 0.8f, 57.0f, -kHouseZ0 - 1.0f}},
                150, 0.06f, 0.4f);
    addPipeRuns(
        {{kPassX1 + 1.8f, 2.0f, kHouseZ0 + 1.0f}, {-kHouseX0 - 1.0f, 57.0f, -kHouseZ0 - 1.0f}}, 150,
        0.06f, 0.4f);
    addPipeRuns({{-kFurnaceHalfX, 2.0f, kHouseZ0 + 0.8f}, {kPassX1, 57.0f, -kFurnaceHalfZ - 0.8f}},
                90, 0.06f, 0.3f);
    addPipeRuns({{-kFurnaceHalfX, 2.0f, kFurnaceHalfZ + 0.8f}, {kPassX1, 57.0f, -kHouseZ0 - 0.8f}},
                90, 0.06f, 0.3f);
    addPipeRuns({{kHouseX0 + 1.0f, 0.8f, kHallZ0 + 1.0f},
                 {-kHouseX0 - 1.0f, kOperatingFloor - 0.6f, kHallZ1 - 1.0f}},
                150, 0.05f, 0.5f);
    addPipeRuns({{50.0f, 0.5f, -34.0f}, {100.0f, 5.0f, 34.0f}}, 60, 0.08f, 0.3f);
    finish();
  }

 private:
  void makeMaterials() {
    auto add = [&](const char* name, glm::vec3 colour, float opacity) {
      return addMaterial(mScene, name, colour, opacity);
    };
    mSteelMat = add("steel", {0.45f, 0.55f, 0.72f}, 0.4f);
    mGratingMat = add("grating", {0.78f, 0.72f, 0.35f}, 0.35f);
    mTubeMat = add("boiler-tubes", {0.85f, 0.5f, 0.3f}, 0.4f);
    mTankMat = add("tanks", {0.86f, 0.86f, 0.9f}, 0.45f);
    mConcreteMat = add("concrete", {0.66f, 0.64f, 0.6f}, 0.5f);
    mSafetyMat = add("safety-yellow", {0.95f, 0.8f, 0.2f}, 0.45f);
    mCladdingMat = add("cladding", {0.55f, 0.72f, 0.66f}, 0.3f);
    mMachineMat = add("machinery", {0.62f, 0.45f, 0.68f}, 0.5f);
    const std::array<glm::vec3, 4> pipeColours = {
        glm::vec3(0.85f, 0.3f, 0.25f), glm::vec3(0.3f, 0.72f, 0.4f), glm::vec3(0.92f, 0.92f, 0.86f),
        glm::vec3(0.3f, 0.5f, 0.92f)};
    for (size_t i = 0; i < pipeColours.size(); ++i) {
      mPipeMats[i] = add(("pipe" + std::to_string(i)).c_str(), pipeColours[i], 0.5f);
      mPipes.emplace_back("pipes" + std::to_string(i), mPipeMats[i]);
      mPipes.back().reserve(150000, 150000);
    }
    mSteel = MeshBuilder("steel", mSteelMat);
    mGrating = MeshBuilder("grating", mGratingMat);
    mTanks = MeshBuilder("tanks", mTankMat);
    mConcrete = MeshBuilder("concrete", mConcreteMat);
    mSafety = MeshBuilder("stairs", mSafetyMat);
    mRails = MeshBuilder("handrails", mSafetyMat);
    mCladding = MeshBuilder("cladding", mCladdingMat);
    mMachine = MeshBuilder("machinery", mMachineMat);
    mSteel.reserve(200000, 100000);
  }

  // Meshes placed many times through Scene::instances.
  void makeUnitMeshes() {
    MeshBuilder tube("unit-tube", mTubeMat);
    tube.addCylinder({0, 0, 0}, {0, 1, 0}, 1.0f, 8, false);
    mUnitTube = addMesh(mScene, std::move(tube).build());

    // A grating panel for one 8 x 6 m bay, top at y = 0: bearing bars every 0.12 m across the
    // bay's short span, cross bars every 1.2 m.
    MeshBuilder panel("grating-panel", mGratingMat);
    for (float x = 0.06f; x < kBayX; x += 0.12f)
      panel.addBox({x - 0.0125f, -0.05f, 0.0f}, {x + 0.0125f, 0.0f, kBayZ});
    for (float z = 0.6f; z < kBayZ; z += 1.2f)
      panel.addBox({0.0f, -0.03f, z - 0.01f}, {kBayX, 0.0f, z + 0.01f});
    mGratingPanel = addMesh(mScene, std::move(panel).build());

    // One stair flight: 3 m up over 4.5 m along +x, 1 m wide centred on z = 0.
    MeshBuilder flight("stair-flight", mSafetyMat);
    constexpr int kSteps = 15;
    for (int s = 0; s < kSteps; ++s) {
      const float x = 4.5f * (static_cast<float>(s) + 0.5f) / kSteps;
      const float y = 3.0f * (static_cast<float>(s) + 1.0f) / kSteps;
      flight.addBox({x - 0.16f, y - 0.04f, -0.48f}, {x + 0.16f, y, 0.48f});
    }
    for (float z : {-0.5f, 0.5f}) {
      flight.addBeam({0.0f, 0.0f, z}, {4.5f, 3.0f, z}, 0.02f, 0.25f);
      flight.addCylinder({0.0f, 1.0f, z}, {4.5f, 4.0f, z}, 0.025f, 6, false);
      for (int p = 0; p <= 3; ++p) {
        const float x = 1.5f * static_cast<float>(p);
        flight.addCylinder({x, 2.0f * x / 3.0f, z}, {x, 2.0f * x / 3.0f + 1.0f, z}, 0.02f, 6,
                           false);
      }
    }
    mStairFlight = addMesh(mScene, std::move(flight).build());
  }

  void addTubeInstance(const glm::vec3& a, const glm::vec3& b, float radius,
                       std::optional<uint32_t> material = std::nullopt) {
    addInstance(mScene, mUnitTube, segmentTransform(a, b, radius), material);
  }

  // A handrail along a closed or open polyline at floor height y: posts and two rails.
  void addHandrail(std::span<const glm::vec3> corners, bool closed) {
    const size_t n = corners.size();
    for (size_t i = 0; i + (closed ? 0 : 1) < n; ++i) {
      const glm::vec3 a = corners[i], b = corners[(i + 1) % n];
      const float length = glm::length(b - a);
      const int posts = std::max(1, static_cast<int>(length / 1.5f));
      for (int p = 0; p < posts; ++p) {
        const glm::vec3 base = glm::mix(a, b, static_cast<float>(p) / static_cast<float>(posts));
        mRails.addCylinder(base, base + glm::vec3(0, 1.1f, 0), 0.022f, 6, false);
      }
      for (float h : {0.55f, 1.1f})
        mRails.addCylinder(a + glm::vec3(0, h, 0), b + glm::vec3(0, h, 0), 0.022f, 6, false);
    }
  }

  void addBoilerHouse() {
    const auto colX = [](int i) { return kHouseX0 + kBayX * static_cast<float>(i); };
    const auto colZ = [](int j) { return kHouseZ0 + kBayZ * static_cast<float>(j); };
    for (int i = 0; i <= kBaysX; ++i)
      for (int j = 0; j <= kBaysZ; ++j)
        addIBeam(mSteel, {colX(i), 0.0f, colZ(j)}, {colX(i), kHouseTop, colZ(j)}, 0.6f, 0.5f,
                 {1, 0, 0});
    for (int level = 1; level <= kLevels; ++level) {
      const float y = kLevelHeight * static_cast<float>(level);
      for (int j = 0; j <= kBaysZ; ++j)
        for (int i = 0; i < kBaysX; ++i)
          addIBeam(mSteel, {colX(i), y - 0.3f, colZ(j)}, {colX(i + 1), y - 0.3f, colZ(j)}, 0.5f,
                   0.25f, {0, 1, 0});
      for (int i = 0; i <= kBaysX; ++i)
        for (int j = 0; j < kBaysZ; ++j)
          addIBeam(mSteel, {colX(i), y - 0.3f, colZ(j)}, {colX(i), y - 0.3f, colZ(j + 1)}, 0.5f,
                   0.25f, {0, 1, 0});
      // Cross bracing in alternate perimeter bays.
      const float y0 = y - kLevelHeight, y1 = y - 0.6f;
      for (int i = level % 2; i < kBaysX; i += 2) {
        for (float z : {colZ(0), colZ(kBaysZ)}) {
          mSteel.addBeam({colX(i), y0, z}, {colX(i + 1), y1, z}, 0.15f, 0.15f);
          mSteel.addBeam({colX(i + 1), y0, z}, {colX(i), y1, z}, 0.15f, 0.15f);
        }
      }
      for (int j = level % 2; j < kBaysZ; j += 2) {
        for (float x : {colX(0), colX(kBaysX)}) {
          mSteel.addBeam({x, y0, colZ(j)}, {x, y1, colZ(j + 1)}, 0.15f, 0.15f, {1, 0, 0});
          mSteel.addBeam({x, y0, colZ(j + 1)}, {x, y1, colZ(j)}, 0.15f, 0.15f, {1, 0, 0});
        }
      }
      if (level == kLevels) break;  // the top is roofed, below
      // Grating floors everywhere but the void around the furnace (bays 3-6 x 1-4, the
      // furnace and the back pass).
      for (int i = 0; i < kBaysX; ++i) {
        for (int j = 0; j < kBaysZ; ++j) {
          if (i >= 3 && i <= 6 && j >= 1 && j <= 4) continue;
          addInstance(mScene, mGratingPanel,
                      glm::translate(glm::mat4(1.0f), {colX(i), y, colZ(j)}));
        }
      }
      const std::array<glm::vec3, 4> voidEdge = {
          glm::vec3(colX(3), y, colZ(1)), glm::vec3(colX(7), y, colZ(1)),
          glm::vec3(colX(7), y, colZ(5)), glm::vec3(colX(3), y, colZ(5))};
      addHandrail(voidEdge, true);
      const std::array<glm::vec3, 4> outerEdge = {
          glm::vec3(colX(0) + 0.4f, y, colZ(0) + 0.4f),
          glm::vec3(colX(kBaysX) - 0.4f, y, colZ(0) + 0.4f),
          glm::vec3(colX(kBaysX) - 0.4f, y, colZ(kBaysZ) - 0.4f),
          glm::vec3(colX(0) + 0.4f, y, colZ(kBaysZ) - 0.4f)};
      addHandrail(outerEdge, true);
    }
    // Roof and the cladding of the upper levels (north wall and both ends; the south side
    // opens onto the turbine hall).
    mCladding.addGrid({kHouseX0, kHouseTop + 0.05f, kHouseZ0}, {0, 0, 2.0f * -kHouseZ0},
                      {2.0f * -kHouseX0, 0, 0}, 9, 6);
    const float cladBottom = kHouseTop - 4.0f * kLevelHeight;
    mCladding.addGrid({kHouseX0, cladBottom, kHouseZ0 - 0.5f}, {2.0f * -kHouseX0, 0, 0},
                      {0, kHouseTop - cladBottom, 0}, 9, 4);
    for (float x : {kHouseX0 - 0.5f, -kHouseX0 + 0.5f})
      mCladding.addGrid({x, cladBottom, kHouseZ0}, {0, 0, 2.0f * -kHouseZ0},
                        {0, kHouseTop - cladBottom, 0}, 6, 4);
    // The ground slab under the whole site's main buildings.
    mConcrete.addBox({kHouseX0 - 4.0f, -0.4f, -90.0f}, {-kHouseX0 + 4.0f, 0.0f, kHallZ1 + 4.0f});
  }

  void addFurnace() {
    // Water walls: tubes side by side, the furnace's whole envelope.
    for (float z : {-kFurnaceHalfZ, kFurnaceHalfZ}) {
      for (float x = -kFurnaceHalfX + 0.5f * kWallTubePitch; x < kFurnaceHalfX; x += kWallTubePitch)
        addTubeInstance({x, kFurnaceBottom, z}, {x, kFurnaceTop, z}, kWallTubeRadius);
    }
    for (float x : {-kFurnaceHalfX, kFurnaceHalfX}) {
      for (float z = -kFurnaceHalfZ + 0.5f * kWallTubePitch; z < kFurnaceHalfZ; z += kWallTubePitch)
        addTubeInstance({x, kFurnaceBottom, z}, {x, kFurnaceTop, z}, kWallTubeRadius);
    }
    // Platen superheaters hanging in the upper furnace: planes of tubes across x.
    for (int p = 0; p < 24; ++p) {
      const float x = -8.625f + 0.75f * static_cast<float>(p);
      for (int t = 0; t < 40; ++t) {
        const float z = -2.34f + 0.12f * static_cast<float>(t);
        addTubeInstance({x, 36.0f, z}, {x, 52.0f, z}, 0.032f);
      }
      mPipes[2].addCylinder({x, 52.3f, -2.6f}, {x, 52.3f, 2.6f}, 0.15f, 10, true);
    }
    // Ring headers at the top and bottom of the walls.
    for (float y : {kFurnaceBottom - 0.2f, kFurnaceTop + 0.2f}) {
      const std::array<glm::vec3, 5> loop = {
          glm::vec3(-kFurnaceHalfX, y, -kFurnaceHalfZ), glm::vec3(kFurnaceHalfX, y, -kFurnaceHalfZ),
          glm::vec3(kFurnaceHalfX, y, kFurnaceHalfZ), glm::vec3(-kFurnaceHalfX, y, kFurnaceHalfZ),
          glm::vec3(-kFurnaceHalfX, y, -kFurnaceHalfZ + 0.5f)};
      const auto path = roundCorners(loop, 0.8f);
      mPipes[0].addTube(path, 0.25f, 16, true);
    }
    // The ash hopper below the furnace and a penthouse above it.
    mMachine.addFrustum({0, 4.0f, 0}, {0, kFurnaceBottom - 0.4f, 0}, 3.0f, 14.0f, 4, false);
    mCladding.addBox({-kFurnaceHalfX - 0.5f, kFurnaceTop + 0.6f, -kFurnaceHalfZ - 0.5f},
                     {kFurnaceHalfX + 0.5f, kFurnaceTop + 3.0f, kFurnaceHalfZ + 0.5f});
    // The steam drum across the top, with its heads.
    const float drumY = 58.5f;
    mTanks.addCylinder({-10.0f, drumY, 0}, {10.0f, drumY, 0}, 1.1f, 32, false);
    mTanks.addEllipsoidCap({10.0f, drumY, 0}, {1, 0, 0}, 1.1f, 0.6f, 0.5f * kPi, 32, 8);
    mTanks.addEllipsoidCap({-10.0f, drumY, 0}, {-1, 0, 0}, 1.1f, 0.6f, 0.5f * kPi, 32, 8);
    // Downcomers from the drum to the bottom headers, outside the north wall.
    for (int d = 0; d < 6; ++d) {
      const float x = -8.0f + 3.2f * static_cast<float>(d);
      const std::array<glm::vec3, 4> path = {
          glm::vec3(x, drumY - 0.8f, -0.6f), glm::vec3(x, drumY - 2.5f, -0.6f),
          glm::vec3(x, drumY - 2.5f, -kFurnaceHalfZ - 1.2f),
          glm::vec3(x, kFurnaceBottom - 0.2f, -kFurnaceHalfZ - 1.2f)};
      mPipes[1].addTube(roundCorners(path, 1.2f), 0.3f, 16, true);
    }
    // Burners: three rows on the front and back walls, each with its coal pipe from below.
    for (float side : {-1.0f, 1.0f}) {
      for (int row = 0; row < 3; ++row) {
        for (int b = 0; b < 4; ++b) {
          const float x = -6.0f + 4.0f * static_cast<float>(b);
          const float y = 14.0f + 4.0f * static_cast<float>(row);
          const glm::vec3 mouth(x, y, side * (kFurnaceHalfZ + 0.1f));
          const glm::vec3 back = mouth + glm::vec3(0, 0, side * 1.8f);
          mMachine.addCylinder(mouth, back, 0.45f, 16, true);
          mMachine.addBox(back + glm::vec3(-0.6f, -0.6f, 0),
                          back + glm::vec3(0.6f, 0.6f, side * 0.8f));
          const std::array<glm::vec3, 3> coal = {back + glm::vec3(0, 0, side * 0.4f),
                                                 back + glm::vec3(0, 0, side * 1.6f),
                                                 glm::vec3(x, 1.0f, back.z + side * 1.6f)};
          mPipes[3].addTube(roundCorners(coal, 0.8f), 0.2f, 12, true);
        }
      }
    }
    // Coal mills along the front at ground level.
    for (int m = 0; m < 4; ++m) {
      const glm::vec3 base(-6.0f + 4.0f * static_cast<float>(m), 0.0f, kFurnaceHalfZ + 5.0f);
      mMachine.addCylinder(base, base + glm::vec3(0, 3.5f, 0), 1.4f, 24, true);
      mMachine.addFrustum(base + glm::vec3(0, 3.5f, 0), base + glm::vec3(0, 5.0f, 0), 1.4f, 0.5f,
                          24, false);
    }
  }

  void addBackPass() {
    // Enclosure walls of touching tubes, like the furnace's.
    for (float z : {-kPassHalfZ, kPassHalfZ}) {
      for (float x = kPassX0 + 0.5f * kWallTubePitch; x < kPassX1; x += kWallTubePitch)
        addTubeInstance({x, kPassBottom, z}, {x, kFurnaceTop, z}, kWallTubeRadius);
    }
    for (float x : {kPassX0, kPassX1}) {
      for (float z = -kPassHalfZ + 0.5f * kWallTubePitch; z < kPassHalfZ; z += kWallTubePitch)
        addTubeInstance({x, kPassBottom, z}, {x, kFurnaceTop, z}, kWallTubeRadius);
    }
    // Superheater, reheater and economiser banks: rows of horizontal tubes across the gas flow.
    constexpr float kPitch = 0.15f;
    for (float bankBottom : {24.0f, 32.0f, 40.0f}) {
      for (int row = 0; row < 16; ++row) {
        const float y = bankBottom + kPitch * static_cast<float>(row);
        for (float x = kPassX0 + 0.3f; x < kPassX1 - 0.2f; x += kPitch)
          addTubeInstance({x, y, -kPassHalfZ + 0.2f}, {x, y, kPassHalfZ - 0.2f}, 0.03f);
      }
      for (float x : {kPassX0 - 0.5f, kPassX1 + 0.5f})
        mPipes[0].addCylinder({x, bankBottom + 1.2f, -kPassHalfZ},
                              {x, bankBottom + 1.2f, kPassHalfZ}, 0.3f, 16, true);
    }
    // The flue gas outlet at the bottom of the pass and its hopper.
    mMachine.addFrustum({0.5f * (kPassX0 + kPassX1), kPassBottom - 6.0f, 0.0f},
                        {0.5f * (kPassX0 + kPassX1), kPassBottom, 0.0f}, 1.5f, 6.0f, 4, false);
  }

  void addStairTowers() {
    // Switchback stairs in two corner bays, two flights a level with a landing between.
    const std::array<glm::vec2, 2> bays = {glm::vec2(kHouseX0 + 1.5f, kHouseZ0 + 1.5f),
                                           glm::vec2(-kHouseX0 - 6.5f, -kHouseZ0 - 4.5f)};
    for (const glm::vec2& bay : bays) {
      for (int level = 0; level < kLevels - 1; ++level) {
        const float y = kLevelHeight * static_cast<float>(level);
        addInstance(mScene, mStairFlight, glm::translate(glm::mat4(1.0f), {bay.x, y, bay.y}));
        const glm::mat4 back =
            glm::rotate(glm::translate(glm::mat4(1.0f), {bay.x + 4.5f, y + 3.0f, bay.y + 1.6f}),
                        kPi, glm::vec3(0, 1, 0));
        addInstance(mScene, mStairFlight, back);
        mSafety.addBox({bay.x + 4.5f, y + 2.95f, bay.y - 0.5f},
                       {bay.x + 5.5f, y + 3.0f, bay.y + 2.1f});
      }
    }
  }

  void addScaffold() {
    // Tube-and-fitting scaffold against the west end: standards, ledgers, transoms, boards.
    const float x0 = kHouseX0 - 3.2f, x1 = kHouseX0 - 1.2f;
    constexpr float kLift = 2.0f;
    constexpr int kLifts = 24;
    constexpr float kRadius = 0.024f;
    const float z0 = kHouseZ0, z1 = -kHouseZ0;
    for (float z = z0; z <= z1 + 1e-3f; z += 2.0f) {
      for (float x : {x0, x1})
        mSteel.addCylinder({x, 0, z}, {x, kLift * kLifts, z}, kRadius, 6, false);
    }
    for (int lift = 1; lift <= kLifts; ++lift) {
      const float y = kLift * static_cast<float>(lift);
      for (float x : {x0, x1}) mSteel.addCylinder({x, y, z0}, {x, y, z1}, kRadius, 6, false);
      for (float z = z0; z <= z1 + 1e-3f; z += 2.0f)
        mSteel.addCylinder({x0 - 0.1f, y + 0.05f, z}, {x1 + 0.1f, y + 0.05f, z}, kRadius, 6, false);
      if (lift % 2 == 0) {
        for (float z = z0; z + 2.0f <= z1 + 1e-3f; z += 2.0f)
          for (int board = 0; board < 5; ++board) {
            const float bx = x0 + 0.2f + 0.33f * static_cast<float>(board);
            mGrating.addBox({bx, y + 0.08f, z + 0.05f}, {bx + 0.3f, y + 0.12f, z + 1.95f});
          }
      }
      // Diagonal bracing on the outer face every fourth lift.
      if (lift % 4 == 0) {
        for (float z = z0; z + 4.0f <= z1 + 1e-3f; z += 8.0f)
          mSteel.addCylinder({x0, y - 8.0f, z}, {x0, y, z + 4.0f}, kRadius, 6, false);
      }
    }
  }

  void addTurbineHall() {
    // Columns on both long sides, roof trusses spanning the hall, purlins, crane rails.
    for (int i = 0; i <= kBaysX; ++i) {
      const float x = kHouseX0 + kBayX * static_cast<float>(i);
      addIBeam(mSteel, {x, 0, kHallZ1}, {x, kHallHeight, kHallZ1}, 0.8f, 0.5f, {1, 0, 0});
      addIBeam(mSteel, {x, 0, kHallZ0 + 0.8f}, {x, kHallHeight, kHallZ0 + 0.8f}, 0.8f, 0.5f,
               {1, 0, 0});
      // A Pratt truss: chords and panels every 2 m.
      const float yBottom = kHallHeight, rise = 3.0f;
      const float span = kHallZ1 - kHallZ0 - 0.8f;
      const int panels = static_cast<int>(span / 2.0f);
      const auto topY = [&](float f) {
        return yBottom + rise * (1.0f - std::fabs(2.0f * f - 1.0f));
      };
      for (int p = 0; p < panels; ++p) {
        const float f0 = static_cast<float>(p) / static_cast<float>(panels);
        const float f1 = static_cast<float>(p + 1) / static_cast<float>(panels);
        const float z0 = kHallZ0 + 0.8f + span * f0, z1 = kHallZ0 + 0.8f + span * f1;
        mSteel.addBeam({x, yBottom, z0}, {x, yBottom, z1}, 0.2f, 0.25f);
        mSteel.addBeam({x, topY(f0), z0}, {x, topY(f1), z1}, 0.2f, 0.25f);
        mSteel.addBeam({x, yBottom, z1}, {x, topY(f1), z1}, 0.12f, 0.12f, {1, 0, 0});
        const bool rising = f1 <= 0.5f;
        mSteel.addBeam({x, yBottom, rising ? z1 : z0},
                       {x, topY(rising ? f0 : f1), rising ? z0 : z1}, 0.12f, 0.12f, {1, 0, 0});
      }
    }
    for (int i = 0; i < kBaysX; ++i) {
      const float xa = kHouseX0 + kBayX * static_cast<float>(i), xb = xa + kBayX;
      for (float z = kHallZ0 + 0.8f; z <= kHallZ1 + 1e-3f; z += 3.0f) {
        const float f = (z - kHallZ0 - 0.8f) / (kHallZ1 - kHallZ0 - 0.8f);
        const float y = kHallHeight + 3.0f * (1.0f - std::fabs(2.0f * f - 1.0f)) + 0.2f;
        mSteel.addBeam({xa, y, z}, {xb, y, z}, 0.12f, 0.2f);
      }
    }
    for (float z : {kHallZ0 + 1.6f, kHallZ1 - 0.8f})
      addIBeam(mSteel, {kHouseX0, 24.0f, z}, {-kHouseX0, 24.0f, z}, 0.7f, 0.4f, {0, 1, 0});
    // The overhead crane: two box girders spanning the hall and a trolley.
    for (float dx : {0.0f, 2.5f})
      mMachine.addBox({-10.0f + dx, 24.4f, kHallZ0 + 1.6f}, {-9.0f + dx, 25.8f, kHallZ1 - 0.8f});
    mMachine.addBox({-10.5f, 25.8f, 30.0f}, {-6.0f, 27.5f, 34.0f});
    // Roof and the south and end walls above the operating floor.
    mCladding.addGrid({kHouseX0, kHallHeight + 3.3f, kHallZ0}, {0, 0, kHallZ1 - kHallZ0},
                      {-2.0f * kHouseX0, 0, 0}, 6, 9);
    mCladding.addGrid({kHouseX0, kOperatingFloor, kHallZ1 + 0.5f}, {-2.0f * kHouseX0, 0, 0},
                      {0, kHallHeight - kOperatingFloor, 0}, 9, 4);
    for (float x : {kHouseX0 - 0.5f, -kHouseX0 + 0.5f})
      mCladding.addGrid({x, kOperatingFloor, kHallZ0}, {0, 0, kHallZ1 - kHallZ0},
                        {0, kHallHeight - kOperatingFloor, 0}, 5, 4);
    // The operating floor: grating bays on a beam grid.
    for (int i = 0; i < kBaysX; ++i)
      for (int j = 0; j < 5; ++j)
        addInstance(mScene, mGratingPanel,
                    glm::translate(glm::mat4(1.0f),
                                   {kHouseX0 + kBayX * static_cast<float>(i), kOperatingFloor,
                                    kHallZ0 + kBayZ * static_cast<float>(j)}));
    // Two turbine-generator sets along x: pedestal, HP/IP/LP casings, generator, crossovers.
    for (float x0 : {-32.0f, 4.0f}) {
      const float zc = 33.0f, deck = kOperatingFloor + 0.5f;
      mConcrete.addBox({x0, 0.0f, zc - 4.0f}, {x0 + 28.0f, deck, zc + 4.0f});
      struct Casing {
        float start, length, radius;
      };
      const std::array<Casing, 5> casings = {Casing{0.5f, 4.0f, 1.6f}, Casing{5.0f, 4.5f, 2.0f},
                                             Casing{10.5f, 5.0f, 3.0f}, Casing{16.5f, 5.0f, 3.0f},
                                             Casing{23.0f, 4.5f, 1.9f}};
      for (const Casing& c : casings) {
        const glm::vec3 a(x0 + c.start, deck + c.radius, zc),
            b(x0 + c.start + c.length, deck + c.radius, zc);
        mMachine.addCylinder(a, b, c.radius, 40, true);
      }
      mMachine.addCylinder({x0, deck + 1.6f, zc}, {x0 + 28.0f, deck + 1.6f, zc}, 0.5f, 16, false);
      for (float dz : {-1.2f, 1.2f}) {
        const std::array<glm::vec3, 4> crossover = {glm::vec3(x0 + 7.0f, deck + 3.5f, zc + dz),
                                                    glm::vec3(x0 + 7.0f, deck + 7.5f, zc + dz),
                                                    glm::vec3(x0 + 19.0f, deck + 7.5f, zc + dz),
                                                    glm::vec3(x0 + 19.0f, deck + 5.5f, zc + dz)};
        mPipes[2].addTube(roundCorners(crossover, 1.5f, 0.2f), 0.6f, 24, true);
      }
      // Condensers under the low-pressure casings.
      mMachine.addBox({x0 + 10.0f, 0.5f, zc - 5.5f},
                      {x0 + 22.0f, kOperatingFloor - 1.0f, zc + 5.5f});
    }
  }

  void addPrecipitatorsAndStack() {
    // Two electrostatic precipitators north of the boiler house: casings on legs over hoppers,
    // with rows of parallel collecting plates inside.
    for (float xc : {-17.5f, 17.5f}) {
      const glm::vec3 lo(xc - 12.0f, 12.0f, -56.0f), hi(xc + 12.0f, 28.0f, -32.0f);
      mCladding.addBox(lo, hi);
      for (int p = 0; p < 40; ++p) {
        const float x = lo.x + 0.3f + 0.6f * static_cast<float>(p);
        mGrating.addGrid({x, lo.y + 1.0f, lo.z + 1.0f}, {0, 0, hi.z - lo.z - 2.0f},
                         {0, hi.y - lo.y - 2.0f, 0}, 4, 2);
      }
      for (int hx = 0; hx < 4; ++hx) {
        for (int hz = 0; hz < 3; ++hz) {
          const glm::vec3 top(lo.x + 3.0f + 6.0f * static_cast<float>(hx), lo.y,
                              lo.z + 4.0f + 8.0f * static_cast<float>(hz));
          mMachine.addFrustum(top, top - glm::vec3(0, 5.0f, 0), 4.2f, 0.6f, 4, false);
        }
        for (int hz = 0; hz <= 3; ++hz) {
          const glm::vec3 foot(lo.x + 6.0f * static_cast<float>(hx), 0.0f,
                               lo.z + 8.0f * static_cast<float>(hz));
          addIBeam(mSteel, foot, foot + glm::vec3(0, lo.y, 0), 0.5f, 0.4f, {1, 0, 0});
        }
      }
      // Inlet duct from the boiler house, outlet duct towards the stack.
      mCladding.addBox({xc - 3.0f, 30.0f, -32.0f}, {xc + 3.0f, 35.0f, kHouseZ0});
      mCladding.addBox({xc - 2.5f, 14.0f, -64.0f}, {xc + 2.5f, 19.0f, -56.0f});
      mCladding.addBox({(xc < 0.0f ? xc - 2.5f : -2.5f), 14.0f, -69.0f},
                       {(xc < 0.0f ? 2.5f : xc + 2.5f), 19.0f, -64.0f});
    }
    // The stack: tapering concrete shell, a liner, platforms and a ladder.
    const glm::vec3 base(0.0f, 0.0f, -76.0f);
    constexpr float kStackHeight = 120.0f;
    mConcrete.addFrustum(base, base + glm::vec3(0, kStackHeight, 0), 5.5f, 3.2f, 48, false);
    mConcrete.addFrustum(base + glm::vec3(0, 10.0f, 0), base + glm::vec3(0, kStackHeight + 2.0f, 0),
                         2.6f, 2.4f, 32, false);
    for (float h : {40.0f, 80.0f, 116.0f}) {
      const float r = 5.5f + (3.2f - 5.5f) * h / kStackHeight;
      mSafety.addAnnulus(base + glm::vec3(0, h, 0), {0, 1, 0}, r, r + 1.2f, 48);
      std::vector<glm::vec3> ring;
      for (int s = 0; s <= 48; ++s) {
        const float a = 2.0f * kPi * static_cast<float>(s) / 48.0f;
        ring.push_back(base +
                       glm::vec3((r + 1.15f) * std::cos(a), h + 1.1f, (r + 1.15f) * std::sin(a)));
      }
      mRails.addTube(ring, 0.03f, 6, false);
    }
    for (float dx : {-0.25f, 0.25f}) {
      mSafety.addCylinder(base + glm::vec3(dx, 0, 5.7f), base + glm::vec3(dx, kStackHeight, 3.4f),
                          0.03f, 6, false);
    }
    for (float h = 0.3f; h < kStackHeight; h += 0.3f) {
      const float r = 5.5f + (3.2f - 5.5f) * h / kStackHeight + 0.2f;
      mSafety.addCylinder(base + glm::vec3(-0.25f, h, r), base + glm::vec3(0.25f, h, r), 0.02f, 4,
                          false);
    }
  }

  void addPipeRackAndTanks() {
    // A three-tier pipe rack from the boiler house east to the tank farm.
    const float x0 = -kHouseX0, x1 = 100.0f;
    for (float x = x0 + 2.0f; x <= x1; x += 6.0f) {
      for (float z : {-3.0f, 3.0f})
        addIBeam(mSteel, {x, 0, z}, {x, 13.0f, z}, 0.35f, 0.3f, {1, 0, 0});
      for (float y : {6.0f, 9.0f, 12.0f})
        addIBeam(mSteel, {x, y, -3.2f}, {x, y, 3.2f}, 0.3f, 0.2f, {0, 1, 0});
    }
    for (int tier = 0; tier < 3; ++tier) {
      const float y = 6.0f + 3.0f * static_cast<float>(tier);
      for (int p = 0; p < 10; ++p) {
        const float radius = 0.1f + 0.25f * mRng.uniform();
        const float z = -2.7f + 0.6f * static_cast<float>(p);
        const glm::vec3 a(x0, y + 0.15f + radius, z);
        const float end = mRng.uniform(60.0f, x1);
        const std::array<glm::vec3, 3> path = {a, glm::vec3(end, a.y, z), glm::vec3(end, 0.5f, z)};
        mPipes[static_cast<size_t>(mRng.uniformInt(0, 3))].addTube(
            roundCorners(path, 3.0f * radius), radius, 12, true);
      }
    }
    // Tank farm: large storage tanks with domed roofs and helical stairs, small process tanks
    // and horizontal bullets on saddles.
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 2; ++j) {
        const glm::vec3 c(62.0f + 17.0f * static_cast<float>(i), 0.0f,
                          -18.0f + 36.0f * static_cast<float>(j));
        const float r = 6.5f + 1.0f * mRng.uniform();
        const float h = 12.0f + 4.0f * mRng.uniform();
        mTanks.addCylinder(c, c + glm::vec3(0, h, 0), r, 48, false);
        mTanks.addEllipsoidCap(c + glm::vec3(0, h, 0), {0, 1, 0}, r, 0.25f * r, 0.5f * kPi, 48, 8);
        std::vector<glm::vec3> helix;
        for (int s = 0; s <= 120; ++s) {
          const float f = static_cast<float>(s) / 120.0f;
          const float a = 1.5f * kPi * f;
          helix.push_back(
              c + glm::vec3((r + 0.9f) * std::cos(a), h * f + 1.0f, (r + 0.9f) * std::sin(a)));
        }
        mRails.addTube(helix, 0.03f, 6, false);
        for (int s = 0; s < 60; ++s) {
          const float f = (static_cast<float>(s) + 0.5f) / 60.0f;
          const float a = 1.5f * kPi * f;
          const glm::vec3 radial(std::cos(a), 0, std::sin(a));
          const glm::vec3 step = c + glm::vec3(0, h * f, 0);
          mSafety.addBeam(step + (r + 0.05f) * radial, step + (r + 0.95f) * radial, 0.3f, 0.04f);
        }
      }
    }
    for (int k = 0; k < 6; ++k) {
      const glm::vec3 c(55.0f + 9.0f * static_cast<float>(k), 0.0f, 0.0f);
      mTanks.addCylinder(c + glm::vec3(0, 1.5f, 0), c + glm::vec3(0, 9.0f, 0), 2.0f, 32, false);
      mTanks.addEllipsoidCap(c + glm::vec3(0, 9.0f, 0), {0, 1, 0}, 2.0f, 0.8f, 0.5f * kPi, 32, 6);
      mTanks.addEllipsoidCap(c + glm::vec3(0, 1.5f, 0), {0, -1, 0}, 2.0f, 0.8f, 0.5f * kPi, 32, 6);
      for (int leg = 0; leg < 4; ++leg) {
        const float a = 0.5f * kPi * static_cast<float>(leg) + 0.25f * kPi;
        const glm::vec3 foot = c + glm::vec3(1.9f * std::cos(a), 0, 1.9f * std::sin(a));
        mSteel.addBeam(foot, foot + glm::vec3(0, 3.0f, 0), 0.2f, 0.2f);
      }
    }
    for (int k = 0; k < 4; ++k) {
      const glm::vec3 c(95.0f, 2.2f, -20.0f + 13.0f * static_cast<float>(k));
      mTanks.addCylinder(c - glm::vec3(0, 0, 4.0f), c + glm::vec3(0, 0, 4.0f), 1.6f, 32, false);
      for (float s : {-1.0f, 1.0f}) {
        mTanks.addEllipsoidCap(c + glm::vec3(0, 0, s * 4.0f), {0, 0, s}, 1.6f, 1.6f, 0.5f * kPi, 32,
                               8);
        mConcrete.addBox(c + glm::vec3(-1.4f, -2.2f, s * 2.5f - 0.4f),
                         c + glm::vec3(1.4f, -1.0f, s * 2.5f + 0.4f));
      }
    }
    mConcrete.addBox({45.0f, -0.3f, -38.0f}, {104.0f, 0.0f, 38.0f});
    // Bund walls around the big tanks.
    mConcrete.addBox({50.0f, 0.0f, -38.0f}, {104.0f, 1.2f, -37.6f});
    mConcrete.addBox({50.0f, 0.0f, 37.6f}, {104.0f, 1.2f, 38.0f});
  }

  void addCoalHandling() {
    // A coal bunker bay west of the boiler house, a conveyor gallery rising to it from the coal
    // yard, and two stockpiles.
    const float bx0 = -70.0f, bx1 = -50.0f;
    for (float x : {bx0, bx1})
      for (float z : {-12.0f, 0.0f, 12.0f})
        addIBeam(mSteel, {x, 0, z}, {x, 40.0f, z}, 0.5f, 0.4f, {1, 0, 0});
    for (float y = 8.0f; y <= 40.0f; y += 8.0f) {
      for (float z : {-12.0f, 0.0f, 12.0f})
        addIBeam(mSteel, {bx0, y, z}, {bx1, y, z}, 0.4f, 0.25f, {0, 1, 0});
      for (float x : {bx0, bx1})
        addIBeam(mSteel, {x, y, -12.0f}, {x, y, 12.0f}, 0.4f, 0.25f, {0, 1, 0});
    }
    for (int b = 0; b < 4; ++b) {
      const glm::vec3 top(-60.0f, 30.0f, -9.0f + 6.0f * static_cast<float>(b));
      mTanks.addCylinder(top, top + glm::vec3(0, 8.0f, 0), 2.6f, 32, true);
      mTanks.addFrustum(top, top - glm::vec3(0, 8.0f, 0), 2.6f, 0.4f, 32, false);
    }
    mCladding.addBox({bx0, 28.0f, -12.0f}, {bx1, 40.0f, 12.0f});
    // Conveyor gallery: two Warren trusses, floor and roof sheets, idler rollers.
    const glm::vec3 start(-140.0f, 2.0f, 0.0f), end(bx0, 36.0f, 0.0f);
    const glm::vec3 dir = glm::normalize(end - start);
    const float length = glm::length(end - start);
    const int panels = static_cast<int>(length / 3.0f);
    const glm::vec3 side(0, 0, 1);
    const glm::vec3 up = glm::normalize(glm::cross(side, dir));
    for (float s : {-1.5f, 1.5f}) {
      const glm::vec3 offset = s * side;
      mSteel.addBeam(start + offset, end + offset, 0.2f, 0.2f, up);
      mSteel.addBeam(start + offset + 2.6f * up, end + offset + 2.6f * up, 0.2f, 0.2f, up);
      for (int p = 0; p < panels; ++p) {
        const glm::vec3 a =
            start + offset + dir * (length * static_cast<float>(p) / static_cast<float>(panels));
        const glm::vec3 b = start + offset +
                            dir * (length * static_cast<float>(p + 1) / static_cast<float>(panels));
        // Warren diagonals alternate between rising and falling.
        if (p % 2 == 0) {
          mSteel.addBeam(a, b + 2.6f * up, 0.1f, 0.1f, side);
        } else {
          mSteel.addBeam(a + 2.6f * up, b, 0.1f, 0.1f, side);
        }
        mSteel.addBeam(b, b + 2.6f * up, 0.1f, 0.1f, side);
      }
    }
    mCladding.addQuad(start - 1.5f * side + 2.7f * up, end - start, 3.0f * side);
    mGrating.addQuad(start - 1.5f * side - 0.1f * up, end - start, 3.0f * side);
    for (float d = 1.0f; d < length; d += 1.5f) {
      const glm::vec3 c = start + dir * d + 0.5f * up;
      mMachine.addCylinder(c - 0.6f * side, c + 0.6f * side, 0.07f, 8, true);
    }
    mMachine.addBox(start + glm::vec3(0.5f, 0.45f, -0.55f), end + glm::vec3(-0.5f, 0.55f, 0.55f));
    for (float z : {-30.0f, 28.0f}) {
      mConcrete.addFrustum({-150.0f, 0, z}, {-150.0f, 14.0f, z}, 22.0f, 0.0f, 32, false);
    }
  }

  void addTransformerYard() {
    // Transformers south of the turbine hall, each with radiator banks of thin fins, and a
    // lattice gantry carrying the lines away.
    for (int t = 0; t < 3; ++t) {
      const glm::vec3 c(-20.0f + 20.0f * static_cast<float>(t), 0.0f, 62.0f);
      mMachine.addBox(c + glm::vec3(-3.0f, 0.0f, -2.0f), c + glm::vec3(3.0f, 5.0f, 2.0f));
      for (float s : {-1.0f, 1.0f}) {
        for (int f = 0; f < 30; ++f) {
          const float x = c.x - 2.9f + 0.2f * static_cast<float>(f);
          mMachine.addBox({x - 0.01f, 0.8f, c.z + s * 2.1f}, {x + 0.01f, 4.4f, c.z + s * 3.3f});
        }
      }
      for (int b = 0; b < 3; ++b) {
        const glm::vec3 foot = c + glm::vec3(-1.5f + 1.5f * static_cast<float>(b), 5.0f, 0.0f);
        mTanks.addFrustum(foot, foot + glm::vec3(0, 3.0f, 0), 0.35f, 0.12f, 12, true);
      }
    }
    for (float x : {-35.0f, 35.0f}) {
      for (float z : {56.0f, 68.0f}) {
        const glm::vec3 foot(x, 0, z);
        for (float dx : {-0.8f, 0.8f})
          for (float dz : {-0.8f, 0.8f})
            mSteel.addBeam(foot + glm::vec3(dx, 0, dz),
                           foot + glm::vec3(dx * 0.4f, 20.0f, dz * 0.4f), 0.12f, 0.12f);
        for (float y = 2.0f; y < 20.0f; y += 2.0f)
          mSteel.addBeam(foot + glm::vec3(-0.8f, y - 2.0f, 0.8f), foot + glm::vec3(0.8f, y, 0.8f),
                         0.06f, 0.06f);
      }
      mSteel.addBeam({x, 20.0f, 56.0f}, {x, 20.0f, 68.0f}, 0.5f, 0.8f);
    }
    for (float z : {58.0f, 62.0f, 66.0f})
      mSteel.addCylinder({-35.0f, 19.0f, z}, {35.0f, 19.0f, z}, 0.03f, 6, false);
  }

  // Manhattan-routed pipe runs within a region: straight legs along the axes joined by bends,
  // flanges at the ends and at joints, a valve on some legs.
  void addPipeRuns(const Region& region, int count, float minRadius, float maxRadius) {
    for (int run = 0; run < count; ++run) {
      const float u = mRng.uniform();
      const float radius = minRadius + (maxRadius - minRadius) * u * u;
      glm::vec3 p(mRng.uniform(region.lo.x, region.hi.x), mRng.uniform(region.lo.y, region.hi.y),
                  mRng.uniform(region.lo.z, region.hi.z));
      std::vector<glm::vec3> points = {p};
      int axis = mRng.uniformInt(0, 2);
      const int legs = mRng.uniformInt(3, 7);
      for (int leg = 0; leg < legs; ++leg) {
        axis = (axis + mRng.uniformInt(1, 2)) % 3;
        const float span = region.hi[axis] - region.lo[axis];
        const float length = mRng.uniform(0.15f, 0.6f) * span;
        glm::vec3 next = p;
        next[axis] += mRng.chance(0.5f) ? length : -length;
        next[axis] = std::clamp(next[axis], region.lo[axis], region.hi[axis]);
        if (std::fabs(next[axis] - p[axis]) < 6.0f * radius + 0.5f) continue;
        points.push_back(next);
        p = next;
      }
      if (points.size() < 2) continue;
      MeshBuilder& mb = mPipes[static_cast<size_t>(mRng.uniformInt(0, 3))];
      const int sides = radius > 0.25f ? 16 : 10;
      mb.addTube(roundCorners(points, 2.5f * radius), radius, sides, true);
      for (size_t k = 0; k + 1 < points.size(); ++k) {
        const glm::vec3 dir = glm::normalize(points[k + 1] - points[k]);
        const float legLength = glm::length(points[k + 1] - points[k]);
        const float inset = std::min(3.0f * radius + 0.1f, 0.3f * legLength);
        for (const glm::vec3& f : {points[k] + dir * inset, points[k + 1] - dir * inset})
          mb.addCylinder(f - 0.04f * dir, f + 0.04f * dir, 1.6f * radius, sides, true);
        if (legLength > 3.0f && mRng.chance(0.3f)) {
          const glm::vec3 m = 0.5f * (points[k] + points[k + 1]);
          mMachine.addCylinder(m - dir * 1.2f * radius, m + dir * 1.2f * radius, 1.5f * radius,
                               sides, true);
          glm::vec3 stemDir = std::fabs(dir.y) > 0.5f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
          mMachine.addCylinder(m, m + stemDir * 3.0f * radius, 0.25f * radius, 6, false);
          mMachine.addAnnulus(m + stemDir * 3.0f * radius, stemDir, 0.0f, 1.2f * radius, 12);
        }
      }
    }
  }

  void finish() {
    addMeshInstance(mScene, std::move(mSteel).build());
    addMeshInstance(mScene, std::move(mGrating).build());
    for (MeshBuilder& pipes : mPipes) addMeshInstance(mScene, std::move(pipes).build());
    addMeshInstance(mScene, std::move(mTanks).build());
    addMeshInstance(mScene, std::move(mConcrete).build());
    addMeshInstance(mScene, std::move(mSafety).build());
    addMeshInstance(mScene, std::move(mRails).build());
    addMeshInstance(mScene, std::move(mCladding).build());
    addMeshInstance(mScene, std::move(mMachine).build());
  }

  Scene& mScene;
  Random mRng;
  uint32_t mSteelMat = 0, mGratingMat = 0, mTubeMat = 0, mTankMat = 0, mConcreteMat = 0,
           mSafetyMat = 0, mCladdingMat = 0, mMachineMat = 0;
  std::array<uint32_t, 4> mPipeMats{};
  uint32_t mUnitTube = 0, mGratingPanel = 0, mStairFlight = 0;
  // One baked mesh a material, created in makeMaterials.
  MeshBuilder mSteel{"", 0};
  MeshBuilder mGrating{"", 0};
  MeshBuilder mTanks{"", 0};
  MeshBuilder mConcrete{"", 0};
  MeshBuilder mSafety{"", 0};
  MeshBuilder mRails{"", 0};
  MeshBuilder mCladding{"", 0};
  MeshBuilder mMachine{"", 0};
  std::vector<MeshBuilder> mPipes;
};

}  // namespace

Scene makePowerPlant(const DataPaths& /*data*/) {
  Scene scene;
  scene.name = "powerplant";
  setStandardLook(scene);
  PowerPlantBuilder(scene).build();

  const auto bounds = scene.bounds();
  // v1: from beyond the west end, level with the furnace's south water wall and looking along
  // it, so the middle column of the frame crosses every tube of that wall (the thesis's deepest
  // view: peak 424, 28M fragments; here about 436 and 31M).
  View v1 = perspectiveView("v1", {-75.0f, 33.0f, kFurnaceHalfZ}, {0.0f, 29.0f, kFurnaceHalfZ},
                            55.0f, 1.0f, 2.0f);
  // v2: standing on the fifth floor inside the boiler house, looking diagonally across it past
  // the furnace: deep everywhere (the thesis's most fragments: 53M, peak 250; here about 42M
  // and 254).
  View v2 = perspectiveView("v2", {-34.0f, 31.7f, kFurnaceHalfZ + 0.3f}, {20.0f, 25.0f, -10.0f},
                            60.0f, 1.0f, 2.0f);
  // v3: outside, from the south-east above the tank farm's pipe rack (thesis: 19M, peak 118;
  // here about 19M and 114).
  View v3 = perspectiveView("v3", {55.0f, 40.0f, 50.0f}, {-2.0f, 27.0f, 0.0f}, 60.0f, 1.0f, 2.0f);
  for (View* view : {&v1, &v2, &v3}) {
    fitDepthRange(view->camera, bounds, 0.5f);
    scene.views.push_back(*view);
  }
  return scene;
}

}  // namespace deepimage::procedural
