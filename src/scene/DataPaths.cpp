#include "deepimage/DataPaths.h"

#include <cstdlib>
#include <system_error>

#include "deepimage/Error.h"

namespace deepimage {

namespace fs = std::filesystem;

namespace {

// An unset and an empty variable mean the same: "use the default".
const char* envOrNull(const char* name) {
  const char* value = std::getenv(name);
  return (value && *value) ? value : nullptr;
}

bool pathExists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}

}  // namespace

DataPaths DataPaths::fromEnvironment() {
  DataPaths paths;
  if (const char* data = envOrNull("DEEPIMAGE_DATA")) {
    paths.data = data;
  } else {
    std::error_code ec;
    const fs::path cwd = fs::current_path(ec);
    // Beside the checkout: tools run from the repository root or a build folder in it.
    const fs::path candidates[] = {ec ? fs::path() : cwd / ".." / "shared" / "data",
                                   fs::path(DEEPIMAGE_SOURCE_DIR) / ".." / "shared" / "data"};
    for (const fs::path& candidate : candidates) {
      if (!candidate.empty() && fs::is_directory(candidate, ec)) {
        paths.data = candidate.lexically_normal();
        break;
      }
    }
  }

  if (const char* cache = envOrNull("DEEPIMAGE_CACHE")) {
    paths.cache = cache;
  } else if (const char* xdg = envOrNull("XDG_CACHE_HOME")) {
    paths.cache = fs::path(xdg) / "deepimage";
  } else if (const char* home = envOrNull("HOME")) {
    paths.cache = fs::path(home) / ".cache" / "deepimage";
  } else {
    // No home at all (a bare container): still somewhere writable and predictable.
    std::error_code ec;
    paths.cache = fs::temp_directory_path(ec) / "deepimage-cache";
  }
  return paths;
}

bool DataPaths::has(const fs::path& relative) const {
  if (relative.is_absolute()) return pathExists(relative);
  return (!data.empty() && pathExists(data / relative)) ||
         (!cache.empty() && pathExists(cache / relative));
}

fs::path DataPaths::require(const fs::path& relative) const {
  if (relative.is_absolute()) {
    if (pathExists(relative)) return relative;
    throw FileError(relative.string(), "no such file");
  }
  std::string looked;
  if (!data.empty()) {
    const fs::path p = data / relative;
    if (pathExists(p)) return p;
    looked += "\n  " + p.string() + " (data directory)";
  } else {
    looked += "\n  (no data directory: DEEPIMAGE_DATA is unset and no ../shared/data was found)";
  }
  if (!cache.empty()) {
    const fs::path p = cache / relative;
    if (pathExists(p)) return p;
    looked += "\n  " + p.string() + " (download cache)";
  }
  throw FileError(relative.string(),
                  "not found; looked in:" + looked +
                      "\nSet DEEPIMAGE_DATA to the folder holding the test meshes, or run "
                      "scripts/install-deps.sh to fetch the Stanford dragon into the cache "
                      "(DEEPIMAGE_CACHE overrides where).");
}

}  // namespace deepimage
