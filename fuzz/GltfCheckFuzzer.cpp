// libFuzzer target for the glTF checker that runs before assimp sees a file: whatever the bytes
// (.gltf JSON or a .glb container), it accepts them or throws deepimage::Error; it never
// crashes, hangs, recurses without bound or allocates without bound.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

#include "deepimage/Error.h"
#include "scene/loaders/LoaderDetail.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // In a folder of its own, where external buffer URIs may point at the file itself.
  static const std::string path = "/tmp/deepimage-fuzz-gltf-" + std::to_string(getpid()) + ".gltf";
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    deepimage::detail::checkGltfFile(path, bytes, bytes.substr(0, 4) == "glTF");
  } catch (const deepimage::Error&) {
    // A clear error is the expected answer to a bad file.
  }
  return 0;
}
