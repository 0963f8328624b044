#pragma once
// The thesis's scene set by name: procedural where the original is not available, real meshes
// from the data directory otherwise. Each scene carries the thesis's named views.
#include <string>
#include <vector>

#include "deepimage/DataPaths.h"
#include "deepimage/Scene.h"

namespace deepimage {

struct SceneInfo {
  std::string name;
  std::string description;
  std::vector<std::string> views;
  bool needsData = false;  // reads meshes from the data directory
};

const std::vector<SceneInfo>& sceneLibrary();
bool isLibraryScene(const std::string& name);
// Builds the named scene; throws Error for an unknown name, FileError for missing data.
Scene makeLibraryScene(const std::string& name, const DataPaths& data);

}  // namespace deepimage
