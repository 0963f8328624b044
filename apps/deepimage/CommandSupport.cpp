#include "CommandSupport.h"

#include <cctype>
#include <charconv>
#include <filesystem>

#include "deepimage/Error.h"
#include "deepimage/SceneLibrary.h"
#include "deepimage/SceneLoader.h"

namespace deepimage::cli {

Size parseSize(const std::string& text) {
  const size_t x = text.find_first_of("xX");
  Size s;
  auto parse = [](std::string_view part, int& out) {
    const auto r = std::from_chars(part.data(), part.data() + part.size(), out);
    return r.ec == std::errc() && r.ptr == part.data() + part.size();
  };
  if (x == std::string::npos || !parse(std::string_view(text).substr(0, x), s.width) ||
      !parse(std::string_view(text).substr(x + 1), s.height))
    throw Error("--size '" + text + "': expected WIDTHxHEIGHT, for example 1920x1080");
  if (s.width < 1 || s.height < 1 || s.width > 16384 || s.height > 16384)
    throw Error("--size '" + text + "': each side must be between 1 and 16384");
  return s;
}

uint64_t parseBytes(const std::string& text) {
  size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  std::string unit = text.substr(used);
  for (char& c : unit) c = char(std::toupper(static_cast<unsigned char>(c)));
  double scale = 0.0;
  if (unit.empty() || unit == "B")
    scale = 1.0;
  else if (unit == "K" || unit == "KB" || unit == "KIB")
    scale = 1024.0;
  else if (unit == "M" || unit == "MB" || unit == "MIB")
    scale = 1024.0 * 1024.0;
  else if (unit == "G" || unit == "GB" || unit == "GIB")
    scale = 1024.0 * 1024.0 * 1024.0;
  if (used == 0 || scale == 0.0 || !(value > 0.0))
    throw Error("'" + text + "': expected a positive size such as 512M or 2G");
  return uint64_t(value * scale);
}

Scene loadScene(const std::string& nameOrPath, const DataPaths& data) {
  if (isLibraryScene(nameOrPath)) return makeLibraryScene(nameOrPath, data);
  if (std::filesystem::exists(nameOrPath)) return loadSceneFile(nameOrPath, data);
  std::string names;
  for (const SceneInfo& info : sceneLibrary()) names += (names.empty() ? "" : ", ") + info.name;
  throw Error("--scene '" + nameOrPath + "': no such scene or file (scenes: " + names +
              "; or give an OBJ, PLY, glTF or JSON scene file)");
}

const View& findView(const Scene& scene, const std::string& name) {
  if (scene.views.empty()) throw Error("scene '" + scene.name + "' has no views");
  if (name.empty()) return scene.views.front();
  if (const View* v = scene.findView(name)) return *v;
  std::string names;
  for (const View& v : scene.views) names += (names.empty() ? "" : ", ") + v.name;
  throw Error("--view '" + name + "': scene '" + scene.name + "' has the views " + names);
}

}  // namespace deepimage::cli
