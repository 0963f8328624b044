#pragma once
// The thesis's test scenes as code: each builder returns a complete Scene (meshes, transparent
// materials, textures, the thesis's named views, light and background). The procedural ones
// ignore `data`; the real-mesh ones (fence, atrium, dragon, bunny) read it and throw the
// FileError from DataPaths::require when their mesh is missing.
#include <filesystem>
#include <glm/glm.hpp>

#include "deepimage/DataPaths.h"
#include "deepimage/Scene.h"

namespace deepimage::procedural {

Scene makeGrids(const DataPaths& data);       // Fig 3.10: layered tessellated grids
Scene makePlanes(const DataPaths& data);      // Fig 5.3(h, i), 6.3(a): 128 textured planes
Scene makeTori(const DataPaths& data);        // Fig 7.18(a): three interlocking tori
Scene makeHairball(const DataPaths& data);    // Fig 5.3(f, g): curved tubes in a sphere
Scene makeSmoke(const DataPaths& data);       // Fig 4.4(b): camera-facing smoke billboards
Scene makePowerPlant(const DataPaths& data);  // Fig 4.4(c), 5.3(a-c): industrial structure
Scene makeBridge(const DataPaths& data);      // Fig 8.12: lamps down a bridge at night (HDR)
Scene makeFence(const DataPaths& data);       // Fig 8.12: chain-link fence before the dragon
Scene makeAtrium(const DataPaths& data);      // Fig 1.1, 3.8, 5.3(d, e): Crytek Sponza
Scene makeDragon(const DataPaths& data);      // Fig 3.7, 7.18(b): the Stanford dragon
Scene makeBunny(const DataPaths& data);       // the Stanford bunny
// Fig 7.18(c): a ship with thin masts, rigging and sails in a glass bottle.
Scene makeShipInBottle(const DataPaths& data);

// Shared by the fence and dragon scenes: a mesh file loaded and placed with its largest extent
// `size`, centred on the y axis and standing on y = 0, every material set to colour and opacity.
Scene loadStandingMesh(const std::filesystem::path& path, float size, const glm::vec3& colour,
                       float opacity);

}  // namespace deepimage::procedural
