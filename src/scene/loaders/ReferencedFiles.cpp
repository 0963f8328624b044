// Files that a scene file names (meshes, textures, material libraries, glTF buffers): they must
// be regular files, and they must lie in the naming file's folder unless the user allows
// otherwise, so that a scene from someone else cannot make deepimage read /etc/passwd.
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <system_error>

#include "deepimage/Error.h"
#include "deepimage/SceneLoader.h"
#include "scene/loaders/LoaderDetail.h"

namespace deepimage {

namespace fs = std::filesystem;

namespace {
std::atomic<bool> gAllowOutside{false};
}  // namespace

void setAllowOutsidePaths(bool allow) {
  gAllowOutside.store(allow);
}

bool allowOutsidePaths() {
  const char* env = std::getenv("DEEPIMAGE_ALLOW_OUTSIDE_PATHS");
  return gAllowOutside.load() || (env && std::strcmp(env, "1") == 0);
}

namespace detail {

void requireRegularFile(const fs::path& path) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (st.type() == fs::file_type::not_found || ec) throw FileError(path.string(), "no such file");
  if (st.type() == fs::file_type::directory)
    throw FileError(path.string(), "is a directory, not a file");
  if (st.type() != fs::file_type::regular)
    throw FileError(path.string(), "not a regular file (a FIFO, socket or device is never read)");
}

bool isInsideFolder(const fs::path& folder, const fs::path& target) {
  std::error_code ec;
  // Canonical on both sides: ".." and symbolic links cannot step out, absolute and relative
  // names of one file agree.
  const fs::path base = fs::weakly_canonical(fs::absolute(folder.empty() ? "." : folder, ec), ec);
  const fs::path full = fs::weakly_canonical(fs::absolute(target, ec), ec);
  auto b = base.begin(), f = full.begin();
  for (; b != base.end(); ++b, ++f) {
    if (b->empty()) continue;  // a trailing separator
    if (f == full.end() || *b != *f) return false;
  }
  return true;
}

void checkInsideFolder(const fs::path& referrer, const fs::path& target, const std::string& what) {
  if (allowOutsidePaths() || isInsideFolder(referrer.parent_path(), target)) return;
  throw FileError(referrer.string(),
                  what + " '" + printable(target.string()) +
                      "' lies outside the scene file's folder; refused (pass "
                      "--allow-outside-paths or set DEEPIMAGE_ALLOW_OUTSIDE_PATHS=1 to allow it)");
}

bool placesFinitely(const Mesh& mesh, const glm::mat4& transform) {
  for (int c = 0; c < 4; ++c)
    for (int r = 0; r < 4; ++r)
      if (!std::isfinite(transform[c][r])) return false;
  if (mesh.positions.empty()) return true;
  glm::vec3 lo = mesh.positions.front(), hi = lo;
  for (const glm::vec3& p : mesh.positions) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  for (int corner = 0; corner < 8; ++corner) {
    const glm::vec4 w =
        transform * glm::vec4((corner & 1) ? hi.x : lo.x, (corner & 2) ? hi.y : lo.y,
                              (corner & 4) ? hi.z : lo.z, 1.0f);
    if (!std::isfinite(w.x) || !std::isfinite(w.y) || !std::isfinite(w.z) || !std::isfinite(w.w))
      return false;
  }
  return true;
}

}  // namespace detail
}  // namespace deepimage
