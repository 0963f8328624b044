#pragma once
// Where real meshes live. Never inside the repository: the shared data directory
// (DEEPIMAGE_DATA, else ../shared/data beside the checkout) and a download cache
// (DEEPIMAGE_CACHE, else $XDG_CACHE_HOME/deepimage or ~/.cache/deepimage) that
// scripts/install-deps.sh fills with the Stanford dragon.
#include <filesystem>
#include <string>

namespace deepimage {

struct DataPaths {
  std::filesystem::path data;   // may be empty when no data directory was found
  std::filesystem::path cache;  // always set

  static DataPaths fromEnvironment();
  // The first existing of data/relative and cache/relative; throws FileError naming every
  // place it looked when neither exists.
  std::filesystem::path require(const std::filesystem::path& relative) const;
  bool has(const std::filesystem::path& relative) const;
};

}  // namespace deepimage
