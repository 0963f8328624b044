#include "TestScenes.h"

#include <map>

#include "deepimage/DataPaths.h"
#include "deepimage/Error.h"
#include "deepimage/ReferenceResolve.h"
#include "deepimage/SceneLibrary.h"

namespace deepimage::test {

View pixelView(int width, int height) {
  Camera c;
  c.projection = Projection::Orthographic;
  c.eye = glm::vec3(0.5f * float(width), 0.5f * float(height), 10.0f);
  c.target = c.eye - glm::vec3(0.0f, 0.0f, 1.0f);
  c.up = glm::vec3(0.0f, 1.0f, 0.0f);
  c.orthoHeight = float(height);
  c.nearPlane = 1.0f;
  c.farPlane = 100.0f;
  return {"pixels", c};
}

Scene triangleScene(std::vector<glm::vec3> positions, std::vector<uint32_t> indices,
                    glm::vec4 color) {
  Scene s;
  s.name = "test";
  Mesh m;
  m.positions = std::move(positions);
  m.indices = std::move(indices);
  s.meshes.push_back(std::move(m));
  s.materials.push_back(Material{"test", color, 1.0f, -1});
  s.instances.push_back(Instance{0, glm::mat4(1.0f), std::nullopt});
  return s;
}

uint64_t TestRandom::next() {
  uint64_t z = (mState += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

float TestRandom::uniform(float lo, float hi) {
  return lo + (hi - lo) * float(next() >> 40) * (1.0f / 16777216.0f);
}

DeepImage captureAll(const Scene& scene, const View& view, int width, int height, int threads,
                     Shading shading, CullMode cull) {
  RasterOptions o;
  o.width = width;
  o.height = height;
  o.threads = threads;
  o.shading = shading;
  o.cull = cull;
  DeepImageCapture capture;
  rasterize(scene, view, o, capture);
  return capture.finish();
}

std::vector<std::string> dataFilesOf(const std::string& scene) {
  static const std::map<std::string, std::vector<std::string>> kFiles = {
      {"fence", {"stanford-dragon/dragon_vrip.ply"}},
      {"dragon", {"stanford-dragon/dragon_vrip.ply"}},
      {"atrium", {"crytek-sponza-partial/sponza.obj"}},
      {"bunny", {"stanford-bunny/bunny.obj"}},
  };
  for (const SceneInfo& info : sceneLibrary()) {
    if (info.name != scene) continue;
    if (!info.needsData) return {};
    const auto found = kFiles.find(scene);
    if (found == kFiles.end())
      throw Error("tests: scene '" + scene + "' needs data; add its files to dataFilesOf()");
    return found->second;
  }
  throw Error("unknown scene '" + scene + "'");
}

std::optional<Scene> sceneIfDataPresent(const std::string& name, std::string& missing) {
  const DataPaths data = DataPaths::fromEnvironment();
  for (const std::string& file : dataFilesOf(name))
    if (!data.has(file)) {
      missing = file + " is in neither " +
                (data.data.empty() ? std::string("(no data directory)") : data.data.string()) +
                " nor " + data.cache.string() +
                " (set DEEPIMAGE_DATA, or run scripts/install-deps.sh)";
      return std::nullopt;
    }
  return makeLibraryScene(name, data);
}

}  // namespace deepimage::test
