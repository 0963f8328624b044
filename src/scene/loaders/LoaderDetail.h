#pragma once
// Pieces shared by the loaders but not part of the public API: in-memory image decoding for
// textures embedded in glTF/GLB files, and the structural checks run before assimp sees a file
// (assimp accepts truncated files and aborts the process on some, see MeshFileChecks.cpp).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "deepimage/Texture.h"

namespace deepimage::detail {

// Decodes PNG/JPEG/TGA/BMP bytes; throws FileError(name, reason) on failure.
Texture decodeTexture(const std::string& name, const uint8_t* bytes, size_t size);

// Reads a whole file; throws FileError on failure.
std::string readFileBytes(const std::filesystem::path& path);

// "truncated JSON at line L, column C: reason" or "invalid JSON ...", from the byte offset and
// message of a nlohmann::json::parse_error.
std::string describeJsonError(std::string_view text, size_t byte, const std::string& what);

// Each throws FileError(path, problem) when the file is truncated or malformed. `bytes` is the
// whole file. The OBJ check warns on stderr about a missing mtllib (the mesh still loads).
void checkObjFile(const std::filesystem::path& path, std::string_view bytes);
void checkPlyFile(const std::filesystem::path& path, std::string_view bytes);
void checkGltfFile(const std::filesystem::path& path, std::string_view bytes, bool binary);

}  // namespace deepimage::detail
