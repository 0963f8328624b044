#pragma once
// Scenes from files: OBJ/MTL, PLY and glTF through assimp, and deepimage's JSON scene format.
// Every failure is a FileError naming the file and the problem.
#include <filesystem>

#include "deepimage/DataPaths.h"
#include "deepimage/Scene.h"

namespace deepimage {

// One mesh file as a scene: its meshes, materials and textures, one identity instance per mesh,
// a framing default view. Textures resolve relative to the file.
Scene loadMeshFile(const std::filesystem::path& path);

// A JSON scene (see docs/SCENE-FORMAT.md): mesh files or library scenes, transforms, material
// overrides, views. Relative paths resolve against the JSON file's folder, then DataPaths.
Scene loadJsonScene(const std::filesystem::path& path, const DataPaths& data);

// Dispatches on the extension: .json, else loadMeshFile.
Scene loadSceneFile(const std::filesystem::path& path, const DataPaths& data);

// Scene files may name files only in their own folder and below it (textures, meshes, material
// libraries, glTF buffers); anything else is a FileError unless allowed here (the CLI's
// --allow-outside-paths) or by DEEPIMAGE_ALLOW_OUTSIDE_PATHS=1. A JSON scene's relative names
// found in the data directories (DataPaths) are always allowed.
void setAllowOutsidePaths(bool allow);
bool allowOutsidePaths();

// Decodes an image file (PNG, JPEG, TGA, BMP) into a Texture with mips.
Texture loadTexture(const std::filesystem::path& path);

}  // namespace deepimage
