#include "deepimage/AtomicFile.h"

#include <unistd.h>

#include <system_error>

#include "deepimage/Error.h"

namespace deepimage::io {

void writeAtomically(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path&)>& write) {
  namespace fs = std::filesystem;
  const fs::path parent = path.parent_path().empty() ? fs::path(".") : path.parent_path();
  if (!fs::is_directory(parent))
    throw FileError(path.string(), "the folder " + parent.string() + " does not exist");
  // A hidden name in the same folder, so the final rename stays on one file system.
  std::string tempName = path.filename().string();
  tempName.insert(0, 1, '.');
  tempName.append(".tmp").append(std::to_string(getpid()));
  const fs::path temp = parent / tempName;
  try {
    write(temp);
    std::error_code ec;
    fs::rename(temp, path, ec);
    if (ec) throw FileError(path.string(), "cannot write: " + ec.message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw;
  }
}

}  // namespace deepimage::io
