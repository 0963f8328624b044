// libFuzzer target for the JSON scene loader: whatever the bytes, loadJsonScene returns a scene
// or throws deepimage::Error (never another exception, a crash or a hang). The scene's folder
// holds one small OBJ, tri.obj, so that inputs can name a real mesh as well as missing ones.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "deepimage/DataPaths.h"
#include "deepimage/Error.h"
#include "deepimage/SceneLoader.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::filesystem::path dir = [] {
    const auto d = std::filesystem::temp_directory_path() /
                   ("deepimage-fuzz-scene-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    if (FILE* f = std::fopen((d / "tri.obj").c_str(), "wb")) {
      std::fputs("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", f);
      std::fclose(f);
    }
    return d;
  }();
  static const std::string path = (dir / "scene.json").string();
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    // No data directories: library scenes that need downloaded meshes fail cleanly.
    const deepimage::Scene scene =
        deepimage::loadJsonScene(path, deepimage::DataPaths{{}, dir / "cache"});
    (void)scene.triangleCount();
  } catch (const deepimage::Error&) {
    // A clear error is the expected answer to a bad file.
  }
  return 0;
}
