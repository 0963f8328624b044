// deepimage cache: where the mesh cache lives and how much it holds; --clear empties it. Only
// the meshes/ folder is touched: the same cache root also holds downloaded data (the dragon).
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <system_error>

#include "Commands.h"
#include "deepimage/DataPaths.h"
#include "deepimage/Error.h"

namespace deepimage::cli {
namespace {

namespace fs = std::filesystem;

int runCache(bool clear) {
  // The folder that loadMeshFile's cache (src/scene/loaders/MeshCache.cpp) writes to.
  const fs::path folder = DataPaths::fromEnvironment().cache / "meshes";
  std::error_code ec;
  uintmax_t bytes = 0, entries = 0;
  if (fs::is_directory(folder, ec)) {
    for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
      if (!e.is_regular_file(ec)) continue;
      bytes += e.file_size(ec);
      ++entries;
    }
  }
  if (clear) {
    fs::remove_all(folder, ec);
    if (ec) throw FileError(folder.string(), "cannot clear the mesh cache: " + ec.message());
    std::printf("cleared %s (%ju entries, %.1f MiB)\n", folder.string().c_str(), entries,
                double(bytes) / (1024.0 * 1024.0));
    return 0;
  }
  std::printf("%s: %ju entries, %.1f MiB\n", folder.string().c_str(), entries,
              double(bytes) / (1024.0 * 1024.0));
  return 0;
}

}  // namespace

CommandRun addCacheCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "cache", "Show the mesh cache folder (DEEPIMAGE_CACHE/meshes) and its size, or clear it");
  auto clear = std::make_shared<bool>(false);
  cmd->add_flag("--clear", *clear, "Remove every cached mesh");
  return [clear] { return runCache(*clear); };
}

}  // namespace deepimage::cli
