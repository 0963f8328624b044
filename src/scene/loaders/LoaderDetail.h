#pragma once
// Pieces shared by the loaders but not part of the public API: in-memory image decoding for
// textures embedded in glTF/GLB files, and the structural checks run before assimp sees a file
// (assimp accepts truncated files and aborts the process on some, see MeshFileChecks.cpp).
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include "deepimage/Scene.h"
#include "deepimage/Texture.h"

namespace deepimage::detail {

// Textures larger than this are refused from their header, before decoding (a 16384-texel
// square, 1 GiB of RGBA8, is the largest).
inline constexpr int kMaxTextureSide = 16384;
inline constexpr uint64_t kMaxTexturePixels = uint64_t(1) << 28;

// Decodes PNG/JPEG/TGA/BMP bytes; throws FileError(name, reason) on failure, and for images
// over the limits above.
Texture decodeTexture(const std::string& name, const uint8_t* bytes, size_t size);

// Whether every corner of the mesh's box stays finite under `transform`: finite inputs whose
// product overflows (scale 3e38, translate 3e38) are refused like non-finite vertices.
bool placesFinitely(const Mesh& mesh, const glm::mat4& transform);

// The same file under any name (hard links, "a/../b"): device and inode, for "load once".
std::string fileIdentity(const std::filesystem::path& path);

// Throws FileError unless `path` is a regular file (after links): a FIFO would block the read.
void requireRegularFile(const std::filesystem::path& path);

// Whether `target` lies in `folder` or below it, after resolving "..", links and absolute names.
bool isInsideFolder(const std::filesystem::path& folder, const std::filesystem::path& target);

// Throws FileError(referrer, ...) when `target`, which `referrer` names as `what` ("texture"),
// lies outside referrer's folder, unless allowOutsidePaths().
void checkInsideFolder(const std::filesystem::path& referrer, const std::filesystem::path& target,
                       const std::string& what);

// Reads a whole regular file; throws FileError on failure.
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
