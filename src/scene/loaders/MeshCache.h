#pragma once
// The binary mesh cache (issue 16 item 4): what loadMeshFile made of a file, stored under
// DataPaths::cache / "meshes" so that a second load skips assimp and image decoding. An entry
// is named by a hash of the file's path and the loader version and holds a hash of the file's
// bytes; it lists the files the load read besides (MTL, buffers, textures) with a hash of their
// bytes, and files it looked for and did not find, and is used only while all of those hold.
// Entries are written atomically and carry a magic, versions, sizes and a checksum: a damaged one
// is ignored.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "deepimage/Scene.h"

namespace deepimage::detail {

// Bump when the loader's output for the same input changes: old entries are then not used.
inline constexpr uint32_t kMeshLoaderVersion = 1;

// What a cold load read, besides the mesh file itself, and what it warned about.
struct MeshLoadRecord {
  std::vector<std::filesystem::path> inputs;   // files whose bytes the scene depends on
  std::vector<std::filesystem::path> missing;  // files looked for and absent
  std::vector<std::string> warnings;           // printed again on a cached load
  bool cacheable = true;                       // false: some warning could not be recorded
};

// The folder the entries live in, and whether DEEPIMAGE_NO_CACHE=1 turns the cache off.
std::filesystem::path meshCacheFolder();
bool meshCacheEnabled();

// 64-bit hash of bytes (not cryptographic; for cache keys and checksums).
uint64_t hashBytes(const void* data, size_t size, uint64_t seed = 0);

// The scene of `path` from the cache if a valid entry exists, else from load(), which is then
// stored. The record's warnings are printed to stderr by whoever recorded them on a cold load,
// and from the entry on a warm one.
Scene loadMeshFileCached(const std::filesystem::path& path,
                         const std::function<Scene(MeshLoadRecord&)>& load);

}  // namespace deepimage::detail
