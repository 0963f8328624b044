#include "ViewerScript.h"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ViewerSettings.h"
#include "deepimage/Error.h"

namespace deepimage::viewer {
namespace {

using nlohmann::json;

class Reader {
 public:
  explicit Reader(std::string path) : mPath(std::move(path)) {}
  [[noreturn]] void fail(const std::string& where, const std::string& problem) const {
    throw FileError(mPath, where + ": " + problem);
  }
  glm::vec3 vec3(const json& j, const std::string& where) const {
    if (!j.is_array() || j.size() != 3) fail(where, "expected 3 numbers");
    glm::vec3 v;
    for (int i = 0; i < 3; ++i) {
      if (!j[size_t(i)].is_number()) fail(where, "expected 3 numbers");
      v[i] = j[size_t(i)].get<float>();
      if (!std::isfinite(v[i])) fail(where, "not a finite number");
    }
    return v;
  }
  std::string text(const json& j, const std::string& where) const {
    if (!j.is_string()) fail(where, "expected a string");
    return j.get<std::string>();
  }

 private:
  std::string mPath;
};

// A setting's value as setSetting takes it: strings as they are, booleans and whole numbers.
std::string settingText(const Reader& r, const json& v, const std::string& where) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_unsigned()) return std::to_string(v.get<uint64_t>());
  r.fail(where, "expected a string, true/false or a whole number >= 0");
}

Camera readCamera(const Reader& r, const json& j, Camera camera, const std::string& where) {
  if (!j.is_object()) r.fail(where, "expected an object with eye, target, up, fov");
  for (const auto& [key, value] : j.items()) {
    if (key == "eye") {
      camera.eye = r.vec3(value, where + ".eye");
    } else if (key == "target") {
      camera.target = r.vec3(value, where + ".target");
    } else if (key == "up") {
      camera.up = r.vec3(value, where + ".up");
    } else if (key == "fov") {
      if (!value.is_number()) r.fail(where + ".fov", "expected degrees in (0, 180)");
      camera.fovYDegrees = value.get<float>();
      if (!(camera.fovYDegrees > 0.0f && camera.fovYDegrees < 180.0f))
        r.fail(where + ".fov", "expected degrees in (0, 180)");
    } else {
      r.fail(where, "unknown key '" + key + "' (eye, target, up, fov)");
    }
  }
  if (camera.eye == camera.target) r.fail(where, "the eye must be away from the target");
  if (glm::length(glm::cross(camera.target - camera.eye, camera.up)) == 0.0f)
    r.fail(where, "up is parallel to the view direction");
  return camera;
}

}  // namespace

Camera ViewerScript::cameraAt(int frame, const Camera& start) const {
  const ScriptKeyframe* before = nullptr;
  for (const ScriptKeyframe& k : keyframes) {
    if (!k.camera) continue;
    if (k.frame <= frame) {
      before = &k;
      continue;
    }
    if (!before) return start;
    return interpolate(*before->camera, *k.camera,
                       float(frame - before->frame) / float(k.frame - before->frame));
  }
  return before ? *before->camera : start;
}

std::vector<std::string> ViewerScript::outputs() const {
  std::vector<std::string> all;
  for (const ScriptKeyframe& k : keyframes)
    for (const std::string* p : {&k.screenshot, &k.windowScreenshot, &k.deepOut, &k.saveView})
      if (!p->empty()) all.push_back(*p);
  return all;
}

ViewerScript readViewerScript(const std::filesystem::path& path, const Scene& scene,
                              const Camera& start) {
  const Reader r(path.string());
  std::ifstream in(path);
  if (!in) throw FileError(path.string(), "cannot open the viewer script");
  json root;
  try {
    root = json::parse(in);
  } catch (const json::parse_error& e) {
    throw FileError(path.string(), std::string("not valid JSON: ") + e.what());
  }
  if (!root.is_object() || !root.contains("keyframes") || !root["keyframes"].is_array())
    r.fail("the script", "expected an object with a \"keyframes\" array");
  for (const auto& [key, value] : root.items())
    if (key != "keyframes") r.fail("the script", "unknown key '" + key + "' (keyframes)");

  ViewerScript script;
  Camera last = start;
  ViewerSettings scratch;  // settings are checked as they are read
  for (size_t i = 0; i < root["keyframes"].size(); ++i) {
    const json& j = root["keyframes"][i];
    const std::string where = "keyframes[" + std::to_string(i) + "]";
    if (!j.is_object() || !j.contains("frame") || !j["frame"].is_number_unsigned())
      r.fail(where, "expected an object with \"frame\": a whole number >= 0");
    ScriptKeyframe k;
    k.frame = int(std::min<uint64_t>(j["frame"].get<uint64_t>(), 1u << 30));
    if (!script.keyframes.empty() && k.frame <= script.keyframes.back().frame)
      r.fail(where, "frames must increase from one keyframe to the next");
    for (const auto& [key, value] : j.items()) {
      const std::string at = where + "." + key;
      if (key == "frame") {
        continue;
      } else if (key == "view" || key == "camera") {
        continue;  // below: a camera key starts from the view when both are given
      } else if (key == "set") {
        if (!value.is_object()) r.fail(at, "expected an object of settings");
        for (const auto& [name, v] : value.items()) {
          k.set.emplace_back(name, settingText(r, v, at + "." + name));
          try {
            setSetting(scratch, name, k.set.back().second);
          } catch (const Error& e) {
            r.fail(at, e.what());
          }
        }
      } else if (key == "screenshot") {
        k.screenshot = r.text(value, at);
      } else if (key == "window_screenshot") {
        k.windowScreenshot = r.text(value, at);
      } else if (key == "deep_out") {
        k.deepOut = r.text(value, at);
      } else if (key == "save_view") {
        k.saveView = r.text(value, at);
      } else if (key == "window_size") {
        if (!value.is_array() || value.size() != 2 || !value[0].is_number_unsigned() ||
            !value[1].is_number_unsigned() || value[0].get<uint64_t>() < 1 ||
            value[1].get<uint64_t>() < 1 || value[0].get<uint64_t>() > 16384 ||
            value[1].get<uint64_t>() > 16384)
          r.fail(at, "expected [width, height], each 1 to 16384");
        k.windowSize = glm::ivec2(value[0].get<int>(), value[1].get<int>());
      } else {
        r.fail(where, "unknown key '" + key +
                          "' (frame, view, camera, set, screenshot, window_screenshot, "
                          "deep_out, save_view, window_size)");
      }
    }
    if (j.contains("view")) {
      const std::string name = r.text(j["view"], where + ".view");
      const View* view = scene.findView(name);
      if (!view) r.fail(where + ".view", "the scene has no view '" + name + "'");
      k.camera = view->camera;
    }
    if (j.contains("camera"))
      k.camera = readCamera(r, j["camera"], k.camera.value_or(last), where + ".camera");
    if (k.camera) last = *k.camera;
    script.keyframes.push_back(std::move(k));
  }
  script.frames = script.keyframes.empty() ? 0 : script.keyframes.back().frame + 1;
  return script;
}

}  // namespace deepimage::viewer
