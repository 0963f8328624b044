// The registry: one line per backend, in BackendKind order.
#include <array>

#include "backend/Backends.h"
#include "deepimage/Error.h"

namespace deepimage {
namespace {

constexpr std::array kBackends{
    BackendInfo{BackendKind::Cpu, "cpu", "rasterize into an LFB and resolve it", true, true,
                backend::checkCpuOptions, backend::makeCpuBackend},
    BackendInfo{BackendKind::Gl, "gl", "the same on OpenGL 4.5 through headless EGL", true, true,
                backend::checkGlOptions, backend::makeGlBackend},
    BackendInfo{BackendKind::Embree, "embree", "the Embree peer, every hit of one ray per pixel",
                false, DEEPIMAGE_HAVE_EMBREE != 0,
#if DEEPIMAGE_HAVE_EMBREE
                backend::checkEmbreeOptions, backend::makeEmbreeBackend
#else
                nullptr, nullptr
#endif
    },
};
static_assert(kBackends.size() == size_t(BackendKind::Count), "one registry line per backend");

constexpr bool inKindOrder() {
  for (size_t i = 0; i < kBackends.size(); ++i)
    if (size_t(kBackends[i].kind) != i) return false;
  return true;
}
static_assert(inKindOrder(), "the registry lists the backends in BackendKind order");

}  // namespace

std::span<const BackendInfo> backends() {
  return kBackends;
}

const BackendInfo& backendInfo(BackendKind kind) {
  return kBackends.at(size_t(kind));
}

const BackendInfo& findBackend(std::string_view name) {
  std::string names;
  for (const BackendInfo& b : kBackends) {
    if (name == b.name) return b;
    names += (names.empty() ? "" : ", ") + std::string(b.name);
  }
  throw Error("--backend '" + printable(std::string(name), 64) + "': the backends are " + names);
}

namespace {

const BackendInfo& availableBackend(BackendKind kind) {
  const BackendInfo& info = backendInfo(kind);
  if (!info.available || !info.create || !info.check)
    throw Error(std::string("--backend ") + info.name +
                ": this build of deepimage has no such backend (built without it)");
  return info;
}

}  // namespace

void checkBackendOptions(BackendKind kind, const FrameOptions& options) {
  availableBackend(kind).check(options);
}

std::unique_ptr<Backend> makeBackend(BackendKind kind) {
  return availableBackend(kind).create();
}

}  // namespace deepimage
