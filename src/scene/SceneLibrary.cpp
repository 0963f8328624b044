#include "deepimage/SceneLibrary.h"

#include "deepimage/Error.h"
#include "scene/procedural/ProceduralScenes.h"

namespace deepimage {

namespace {

using Builder = Scene (*)(const DataPaths&);

struct Entry {
  SceneInfo info;
  Builder build;
};

// The registry: one row a scene. View names must match what each builder creates (the tests
// check); the first is the default view.
const std::vector<Entry>& entries() {
  static const std::vector<Entry> kEntries = {
      {{"grids",
        "layered tessellated grids, orthographic (thesis Fig 3.10)",
        {"fill", "quarter", "oblique"},
        false},
       procedural::makeGrids},
      {{"planes",
        "128 textured planes, sorted (fwd) and reverse sorted (rev) (Fig 5.3, 6.3)",
        {"fwd", "rev"},
        false},
       procedural::makePlanes},
      {{"tori",
        "three interlocking tori, every surface kept (Fig 7.18a)",
        {"default", "front", "top"},
        false},
       procedural::makeTori},
      {{"ship",
        "a ship in a glass bottle: thin masts, rigging and sails (Fig 7.18c)",
        {"default", "side", "bow"},
        false},
       procedural::makeShipInBottle},
      {{"hairball",
        "curly tubes filling a sphere, sorted geometry (Fig 5.3f, g)",
        {"fwd", "rev"},
        false},
       procedural::makeHairball},
      {{"smoke", "6,734 camera-facing smoke billboards in a plume (Fig 4.4b)", {"default"}, false},
       procedural::makeSmoke},
      {{"powerplant",
        "procedural industrial plant, over 1M triangles, very deep (Fig 5.3a-c)",
        {"v1", "v2", "v3"},
        false},
       procedural::makePowerPlant},
      {{"fence",
        "a chain-link fence in front of the Stanford dragon (Fig 8.12)",
        {"default"},
        true},
       procedural::makeFence},
      {{"bridge",
        "lamps down a bridge at night, HDR emissive, glass railings (Fig 8.12 stand-in)",
        {"default", "far"},
        false},
       procedural::makeBridge},
      {{"atrium", "the Crytek Sponza atrium, transparent (Fig 3.8, 5.3d, e)", {"v1", "v2"}, true},
       procedural::makeAtrium},
      {{"dragon", "the Stanford dragon, 871K triangles, transparent (Fig 3.7)", {"default"}, true},
       procedural::makeDragon},
      {{"bunny", "the Stanford bunny, transparent", {"default"}, true}, procedural::makeBunny},
  };
  return kEntries;
}

}  // namespace

const std::vector<SceneInfo>& sceneLibrary() {
  static const std::vector<SceneInfo> kInfos = [] {
    std::vector<SceneInfo> infos;
    for (const Entry& entry : entries()) infos.push_back(entry.info);
    return infos;
  }();
  return kInfos;
}

bool isLibraryScene(const std::string& name) {
  for (const Entry& entry : entries())
    if (entry.info.name == name) return true;
  return false;
}

Scene makeLibraryScene(const std::string& name, const DataPaths& data) {
  for (const Entry& entry : entries())
    if (entry.info.name == name) return entry.build(data);
  std::string valid;
  for (const Entry& entry : entries()) valid += (valid.empty() ? "" : ", ") + entry.info.name;
  throw Error("unknown scene '" + name + "'; the library has: " + valid);
}

}  // namespace deepimage
