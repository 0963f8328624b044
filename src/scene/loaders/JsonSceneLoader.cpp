// deepimage's JSON scene format (docs/SCENE-FORMAT.md): mesh files and library scenes placed
// with transforms, material overrides and named views. Every error names the JSON file and the
// JSON path of the offending value, and unknown keys are errors so that typos do not pass
// silently.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>
#include <initializer_list>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <system_error>

#include "deepimage/Error.h"
#include "deepimage/SceneLibrary.h"
#include "deepimage/SceneLoader.h"
#include "scene/loaders/LoaderDetail.h"

namespace deepimage {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kMaxImageSize = 16384;

std::string lowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string child(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

std::string item(const std::string& parent, size_t i) {
  return parent + "[" + std::to_string(i) + "]";
}

// What a sub-scene (mesh file or library scene) contributes once merged: its meshes are
// already in the scene; these instances are placed again for every object that uses it.
struct Part {
  std::vector<Instance> instances;
};

class JsonSceneLoader {
 public:
  JsonSceneLoader(const fs::path& path, const DataPaths& data)
      : mPath(path), mFolder(path.parent_path()), mData(data) {}

  Scene load() {
    try {
      return loadChecked();
    } catch (const json::exception& e) {
      // A value of a type no check below foresaw: still this file's error, not an internal one.
      fail("", std::string("unexpected JSON: ") + e.what());
    }
  }

 private:
  Scene loadChecked() {
    const std::string text = detail::readFileBytes(mPath);
    const json root = parse(text);
    expectObject(root, "");
    checkKeys(root, "", {"name", "size", "background", "light", "materials", "objects", "views"});

    mScene.name = root.contains("name") ? str(root["name"], "name") : mPath.stem().string();
    if (root.contains("size")) readSize(root["size"]);
    if (root.contains("background")) mScene.background = color(root["background"], "background");
    if (root.contains("light")) readLight(root["light"]);
    if (root.contains("materials")) readMaterials(root["materials"]);
    if (!root.contains("objects")) fail("objects", "missing: a scene needs at least one object");
    readObjects(root["objects"]);
    if (mScene.triangleCount() == 0) fail("objects", "the objects have no triangles");
    if (root.contains("views")) readViews(root["views"]);
    if (mScene.views.empty()) mScene.views.push_back(mScene.framingView());
    return std::move(mScene);
  }

  [[noreturn]] void fail(const std::string& where, const std::string& problem) const {
    throw FileError(mPath.string(), (where.empty() ? "" : where + ": ") + problem);
  }

  json parse(const std::string& text) const {
    // Keys and array positions on the way down, to name the value a number too large for a
    // double (1e999) stopped the parser at: out_of_range carries no position of its own.
    std::vector<std::string> path;
    std::vector<size_t> index;
    std::string key;
    const json::parser_callback_t track = [&](int, json::parse_event_t event, json& j) {
      using E = json::parse_event_t;
      if (event == E::key && j.is_string()) key = j.get<std::string>();
      if (event == E::object_start || event == E::array_start) {
        std::string at = path.empty() ? "" : path.back();
        if (!index.empty() && index.back() != size_t(-1))
          at = item(at, index.back());
        else if (!key.empty())
          at = child(at, key);
        path.push_back(at);
        index.push_back(event == E::array_start ? 0 : size_t(-1));
        key.clear();
      } else if (event == E::object_end || event == E::array_end) {
        if (!path.empty()) path.pop_back(), index.pop_back();
        if (!index.empty() && index.back() != size_t(-1)) ++index.back();
        key.clear();
      } else if (event == E::value && !index.empty() && index.back() != size_t(-1)) {
        ++index.back();
      }
      return true;
    };
    try {
      return json::parse(text, track, /*allow_exceptions=*/true, /*ignore_comments=*/true);
    } catch (const json::parse_error& e) {
      fail("", detail::describeJsonError(text, e.byte, e.what()));
    } catch (const json::exception& e) {
      std::string where = path.empty() ? "" : path.back();
      if (!index.empty() && index.back() != size_t(-1))
        where = item(where, index.back());
      else if (!key.empty())
        where = child(where, key);
      fail(printable(where, 128), std::string("number out of range (") + e.what() + ")");
    }
  }

  // ---- typed access ----

  void expectObject(const json& j, const std::string& where) const {
    if (!j.is_object()) fail(where, "expected an object");
  }

  void checkKeys(const json& obj, const std::string& where,
                 std::initializer_list<const char*> allowed) const {
    for (const auto& [key, value] : obj.items()) {
      bool known = false;
      for (const char* a : allowed) known = known || key == a;
      if (known) continue;
      std::string list;
      for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(child(where, key), "unknown key (expected one of: " + list + ")");
    }
  }

  std::string str(const json& j, const std::string& where) const {
    if (!j.is_string()) fail(where, "expected a string");
    return j.get<std::string>();
  }

  float number(const json& j, const std::string& where) const {
    if (!j.is_number()) fail(where, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v) || std::abs(v) > 3.4e38) fail(where, "number out of range");
    return static_cast<float>(v);
  }

  std::vector<float> numbers(const json& j, const std::string& where,
                             std::initializer_list<size_t> sizes, const char* expected) const {
    bool sizeOk = false;
    if (j.is_array())
      for (size_t s : sizes) sizeOk = sizeOk || j.size() == s;
    if (!sizeOk) fail(where, std::string("expected ") + expected);
    std::vector<float> out;
    for (size_t i = 0; i < j.size(); ++i) {
      if (!j[i].is_number()) fail(where, std::string("expected ") + expected);
      out.push_back(number(j[i], item(where, i)));
    }
    return out;
  }

  glm::vec3 vec3(const json& j, const std::string& where) const {
    const auto v = numbers(j, where, {3}, "3 numbers");
    return {v[0], v[1], v[2]};
  }

  // RGB or RGBA in [0, 1]; alpha defaults to 1.
  glm::vec4 color(const json& j, const std::string& where) const {
    const auto v = numbers(j, where, {3, 4}, "3 or 4 numbers (r, g, b[, a])");
    for (size_t i = 0; i < v.size(); ++i)
      if (v[i] < 0.0f || v[i] > 1.0f) fail(item(where, i), "colour components lie in [0, 1]");
    return {v[0], v[1], v[2], v.size() == 4 ? v[3] : 1.0f};
  }

  // ---- paths ----

  // Relative paths resolve against the JSON file's folder, then the data directories.
  fs::path resolve(const std::string& name, const std::string& where) const {
    const fs::path given(name);
    std::error_code ec;
    const auto usable = [&](const fs::path& file) {
      try {
        detail::requireRegularFile(file);
      } catch (const FileError& e) {
        rethrowWithContext(e, mPath.string() + " " + where);
      }
      detail::checkInsideFolder(mPath, file, where + ":");
      return file;
    };
    if (given.is_absolute()) {
      if (fs::exists(given, ec)) return usable(given);
      throw FileError(given.string(),
                      "no such file (named by " + printable(mPath.string()) + " " + where + ")");
    }
    const fs::path local = (mFolder / given).lexically_normal();
    if (fs::exists(local, ec)) return usable(local);
    if (mData.has(given)) return mData.require(given);
    std::string also;
    if (!mData.data.empty()) also += (mData.data / given).string();
    if (!mData.cache.empty())
      also += (also.empty() ? "" : " and ") + (mData.cache / given).string();
    throw FileError(local.string(),
                    "no such file (named by " + printable(mPath.string()) + " " + where +
                        (also.empty() ? "" : "; also looked in " + printable(also)) +
                        "; set DEEPIMAGE_DATA to the folder holding it)");
  }

  // A broken mesh file is that file's error; say which object named it.
  [[noreturn]] static void rethrowWithContext(const FileError& e, const std::string& context) {
    std::string problem = e.what();
    const std::string prefix = printable(e.path()) + ": ";
    if (problem.rfind(prefix, 0) == 0) problem = problem.substr(prefix.size());
    throw FileError(e.path(), problem + " (named by " + context + ")");
  }

  // ---- top-level sections ----

  void readSize(const json& j) {
    const auto v = numbers(j, "size", {2}, "2 numbers (width, height)");
    for (size_t i = 0; i < 2; ++i) {
      if (v[i] < 1.0f || v[i] > kMaxImageSize || v[i] != std::floor(v[i]))
        fail(item("size", i),
             "expected a whole number of pixels in 1.." + std::to_string(kMaxImageSize));
    }
    mScene.defaultWidth = static_cast<int>(v[0]);
    mScene.defaultHeight = static_cast<int>(v[1]);
  }

  void readLight(const json& j) {
    expectObject(j, "light");
    checkKeys(j, "light", {"direction", "color", "ambient"});
    if (j.contains("direction")) {
      const glm::vec3 d = vec3(j["direction"], "light.direction");
      if (glm::length(d) == 0.0f) fail("light.direction", "must not be zero");
      mScene.light.direction = d;
    }
    if (j.contains("color")) mScene.light.color = rgb(j["color"], "light.color");
    if (j.contains("ambient")) mScene.light.ambient = rgb(j["ambient"], "light.ambient");
  }

  // Light colours may exceed 1 (brighter than white) but not go negative.
  glm::vec3 rgb(const json& j, const std::string& where) const {
    const glm::vec3 c = vec3(j, where);
    if (c.x < 0.0f || c.y < 0.0f || c.z < 0.0f) fail(where, "colour components must be >= 0");
    return c;
  }

  void readMaterials(const json& j) {
    if (!j.is_array()) fail("materials", "expected an array");
    for (size_t i = 0; i < j.size(); ++i) {
      const std::string where = item("materials", i);
      const json& m = j[i];
      expectObject(m, where);
      checkKeys(m, where, {"name", "color", "opacity", "texture", "emission"});
      Material mat;
      if (!m.contains("name")) fail(where, "missing name");
      mat.name = str(m["name"], child(where, "name"));
      if (mMaterialByName.count(mat.name))
        fail(child(where, "name"), "a material named '" + mat.name + "' already exists");
      if (m.contains("color")) mat.baseColor = color(m["color"], child(where, "color"));
      if (m.contains("opacity")) {
        mat.opacity = number(m["opacity"], child(where, "opacity"));
        if (mat.opacity < 0.0f || mat.opacity > 1.0f)
          fail(child(where, "opacity"), "expected a number in [0, 1]");
      }
      if (m.contains("emission")) {
        mat.emission = number(m["emission"], child(where, "emission"));
        if (!(mat.emission >= 1.0f) || !std::isfinite(mat.emission))
          fail(child(where, "emission"), "expected a finite number >= 1");
      }
      if (m.contains("texture")) {
        const std::string w = child(where, "texture");
        const fs::path file = resolve(str(m["texture"], w), w);
        mat.diffuseTexture = texture(file, w);
      }
      mMaterialByName[mat.name] = static_cast<uint32_t>(mScene.materials.size());
      mScene.materials.push_back(std::move(mat));
    }
  }

  int32_t texture(const fs::path& file, const std::string& where) {
    // By file identity: one texture under two names (hard links, "a/../b") loads once.
    const std::string key = detail::fileIdentity(file);
    if (auto it = mTextureByPath.find(key); it != mTextureByPath.end()) return it->second;
    try {
      mScene.textures.push_back(loadTexture(file));
    } catch (const FileError& e) {
      rethrowWithContext(e, mPath.string() + " " + where);
    }
    const auto index = static_cast<int32_t>(mScene.textures.size() - 1);
    mTextureByPath[key] = index;
    return index;
  }

  // ---- objects ----

  void readObjects(const json& j) {
    if (!j.is_array()) fail("objects", "expected an array");
    if (j.empty()) fail("objects", "empty: a scene needs at least one object");
    for (size_t i = 0; i < j.size(); ++i) {
      const std::string where = item("objects", i);
      const json& o = j[i];
      expectObject(o, where);
      checkKeys(o, where, {"name", "mesh", "library", "transform", "matrix", "material"});
      if (o.contains("name")) str(o["name"], child(where, "name"));
      if (o.contains("mesh") == o.contains("library"))
        fail(where, "expected exactly one of \"mesh\" (a file) and \"library\" (a scene name)");
      if (o.contains("transform") && o.contains("matrix"))
        fail(where, "give either \"transform\" or \"matrix\", not both");

      glm::mat4 transform(1.0f);
      if (o.contains("transform"))
        transform = readTransform(o["transform"], child(where, "transform"));
      if (o.contains("matrix")) transform = readMatrix(o["matrix"], child(where, "matrix"));

      std::optional<uint32_t> material;
      if (o.contains("material")) {
        const std::string w = child(where, "material");
        const std::string name = str(o["material"], w);
        const auto it = mMaterialByName.find(name);
        if (it == mMaterialByName.end()) {
          std::string known;
          for (const auto& [n, index] : mMaterialByName) known += (known.empty() ? "" : ", ") + n;
          fail(w, "no material named '" + name + "' in materials" +
                      (known.empty() ? " (there are none)" : " (defined: " + known + ")"));
        }
        material = it->second;
      }

      const Part& part = o.contains("mesh") ? meshPart(o["mesh"], child(where, "mesh"))
                                            : libraryPart(o["library"], child(where, "library"));
      for (const Instance& inst : part.instances) {
        Instance placed = inst;
        placed.transform = transform * inst.transform;
        if (!detail::placesFinitely(mScene.meshes[placed.mesh], placed.transform))
          fail(o.contains("transform") ? child(where, "transform")
               : o.contains("matrix")  ? child(where, "matrix")
                                       : where,
               "places the mesh's positions out of the float range (non-finite)");
        if (material) placed.material = material;
        mScene.instances.push_back(placed);
      }
    }
  }

  const Part& meshPart(const json& j, const std::string& where) {
    const fs::path file = resolve(str(j, where), where);
    const std::string key = "file:" + file.string();
    if (auto it = mParts.find(key); it != mParts.end()) return it->second;
    if (lowerExtension(file) == ".json")
      fail(where, "a scene file cannot be used as a mesh; list its objects here instead");
    Scene sub;
    try {
      sub = loadMeshFile(file);
    } catch (const FileError& e) {
      rethrowWithContext(e, mPath.string() + " " + where);
    }
    return mParts[key] = merge(std::move(sub));
  }

  const Part& libraryPart(const json& j, const std::string& where) {
    const std::string name = str(j, where);
    const std::string key = "library:" + name;
    if (auto it = mParts.find(key); it != mParts.end()) return it->second;
    if (!isLibraryScene(name)) {
      std::string known;
      for (const SceneInfo& info : sceneLibrary()) known += (known.empty() ? "" : ", ") + info.name;
      fail(where, "no library scene named '" + name + "' (known: " + known + ")");
    }
    Scene sub;
    try {
      sub = makeLibraryScene(name, mData);
    } catch (const FileError& e) {
      rethrowWithContext(e, mPath.string() + " " + where);
    } catch (const Error& e) {
      fail(where, e.what());
    }
    return mParts[key] = merge(std::move(sub));
  }

  // Appends a sub-scene's textures, materials and meshes, renumbering their references.
  Part merge(Scene sub) {
    const auto materialBase = static_cast<uint32_t>(mScene.materials.size());
    const auto meshBase = static_cast<uint32_t>(mScene.meshes.size());
    // A texture file that another object (or this scene's materials) already brought is kept
    // once: the sub-scene's copy is dropped and its materials point at the first.
    std::vector<int32_t> textureIndex;
    for (Texture& t : sub.textures) {
      std::error_code ec;
      const bool isFile = fs::is_regular_file(t.name(), ec);
      const std::string key = isFile ? detail::fileIdentity(t.name()) : "";
      if (auto it = mTextureByPath.find(key); isFile && it != mTextureByPath.end()) {
        textureIndex.push_back(it->second);
        continue;
      }
      textureIndex.push_back(static_cast<int32_t>(mScene.textures.size()));
      if (isFile) mTextureByPath[key] = textureIndex.back();
      mScene.textures.push_back(std::move(t));
    }
    for (Material& m : sub.materials) {
      if (m.diffuseTexture >= 0) m.diffuseTexture = textureIndex[size_t(m.diffuseTexture)];
      mScene.materials.push_back(std::move(m));
    }
    if (sub.materials.empty()) mScene.materials.push_back(Material{"default"});
    for (Mesh& m : sub.meshes) {
      m.material = sub.materials.empty() ? materialBase : m.material + materialBase;
      mScene.meshes.push_back(std::move(m));
    }
    Part part;
    for (Instance inst : sub.instances) {
      inst.mesh += meshBase;
      if (inst.material) *inst.material += materialBase;
      part.instances.push_back(inst);
    }
    return part;
  }

  // T * R * S: scale first, then rotate, then translate.
  glm::mat4 readTransform(const json& j, const std::string& where) const {
    expectObject(j, where);
    checkKeys(j, where, {"translate", "rotate", "scale"});
    glm::mat4 m(1.0f);
    if (j.contains("translate"))
      m = glm::translate(m, vec3(j["translate"], child(where, "translate")));
    if (j.contains("rotate")) m = m * readRotation(j["rotate"], child(where, "rotate"));
    if (j.contains("scale")) {
      const std::string w = child(where, "scale");
      glm::vec3 s;
      if (j["scale"].is_number()) {
        s = glm::vec3(number(j["scale"], w));
      } else {
        const auto v = numbers(j["scale"], w, {3}, "a number or 3 numbers");
        s = {v[0], v[1], v[2]};
      }
      if (s.x == 0.0f || s.y == 0.0f || s.z == 0.0f) fail(w, "a zero scale flattens the object");
      m = glm::scale(m, s);
    }
    return m;
  }

  // [x, y, z]: Euler angles in degrees, applied about x, then y, then z (R = Rz Ry Rx).
  // {"axis": [x, y, z], "angle": degrees}: a rotation about one axis.
  glm::mat4 readRotation(const json& j, const std::string& where) const {
    if (j.is_array()) {
      const auto e = numbers(j, where, {3}, "3 Euler angles in degrees or {\"axis\", \"angle\"}");
      glm::mat4 r(1.0f);
      r = glm::rotate(r, glm::radians(e[2]), glm::vec3(0, 0, 1));
      r = glm::rotate(r, glm::radians(e[1]), glm::vec3(0, 1, 0));
      r = glm::rotate(r, glm::radians(e[0]), glm::vec3(1, 0, 0));
      return r;
    }
    if (!j.is_object())
      fail(where, "expected 3 Euler angles in degrees or {\"axis\": [x, y, z], \"angle\": deg}");
    checkKeys(j, where, {"axis", "angle"});
    if (!j.contains("axis") || !j.contains("angle"))
      fail(where, "an axis-angle rotation needs both \"axis\" and \"angle\"");
    const glm::vec3 axis = vec3(j["axis"], child(where, "axis"));
    if (glm::length(axis) == 0.0f) fail(child(where, "axis"), "must not be zero");
    const float angle = number(j["angle"], child(where, "angle"));
    return glm::rotate(glm::mat4(1.0f), glm::radians(angle), glm::normalize(axis));
  }

  // 16 numbers, row by row as the matrix is written on paper (translation in 3, 7, 11).
  glm::mat4 readMatrix(const json& j, const std::string& where) const {
    const auto v = numbers(j, where, {16}, "16 numbers (a 4x4 matrix, row by row)");
    glm::mat4 m;
    for (int row = 0; row < 4; ++row)
      for (int col = 0; col < 4; ++col) m[col][row] = v[static_cast<size_t>(row * 4 + col)];
    if (glm::determinant(m) == 0.0f) fail(where, "the matrix is singular");
    return m;
  }

  // ---- views ----

  void readViews(const json& j) {
    if (!j.is_array()) fail("views", "expected an array");
    const auto [lo, hi] = mScene.bounds();
    // In double, as Scene::framingView: float overflows for coordinates near 1e19.
    const glm::vec3 centre = glm::vec3(0.5 * (glm::dvec3(lo) + glm::dvec3(hi)));
    const float radius = std::max(float(0.5 * glm::length(glm::dvec3(hi) - glm::dvec3(lo))),
                                  std::numeric_limits<float>::min());
    for (size_t i = 0; i < j.size(); ++i) {
      const std::string where = item("views", i);
      const json& v = j[i];
      expectObject(v, where);
      checkKeys(
          v, where,
          {"name", "projection", "eye", "target", "up", "fov", "height", "near", "far", "dof"});
      View view;
      view.name = v.contains("name") ? str(v["name"], child(where, "name"))
                                     : (i == 0 ? "default" : "view" + std::to_string(i));
      if (mScene.findView(view.name))
        fail(child(where, "name"), "a view named '" + view.name + "' already exists");
      Camera& cam = view.camera;
      if (v.contains("projection")) {
        const std::string p = str(v["projection"], child(where, "projection"));
        if (p == "perspective")
          cam.projection = Projection::Perspective;
        else if (p == "orthographic")
          cam.projection = Projection::Orthographic;
        else
          fail(child(where, "projection"), "expected \"perspective\" or \"orthographic\"");
      }
      if (v.contains("eye")) cam.eye = vec3(v["eye"], child(where, "eye"));
      if (v.contains("target")) cam.target = vec3(v["target"], child(where, "target"));
      if (v.contains("up")) cam.up = vec3(v["up"], child(where, "up"));
      const glm::vec3 forward = cam.target - cam.eye;
      if (glm::length(forward) == 0.0f) fail(where, "eye and target coincide");
      if (glm::length(glm::cross(forward, cam.up)) <= 1e-6f * glm::length(forward))
        fail(child(where, "up"), "parallel to the viewing direction (or zero)");
      if (v.contains("fov")) {
        cam.fovYDegrees = number(v["fov"], child(where, "fov"));
        if (cam.fovYDegrees <= 0.0f || cam.fovYDegrees >= 180.0f)
          fail(child(where, "fov"), "expected degrees between 0 and 180");
      }
      if (v.contains("height")) {
        cam.orthoHeight = number(v["height"], child(where, "height"));
        if (cam.orthoHeight <= 0.0f) fail(child(where, "height"), "expected a positive number");
      }
      // Omitted clip planes hug the scene's bounding sphere, for depth precision.
      const float distance = float(glm::length(glm::dvec3(centre) - glm::dvec3(cam.eye)));
      const float farAuto = distance + radius * 1.1f;
      cam.farPlane = v.contains("far") ? number(v["far"], child(where, "far")) : farAuto;
      cam.nearPlane = v.contains("near") ? number(v["near"], child(where, "near"))
                                         : std::max(distance - radius * 1.1f, farAuto * 1e-3f);
      if (cam.projection == Projection::Perspective && cam.nearPlane <= 0.0f)
        fail(child(where, "near"), "a perspective view needs near > 0");
      if (cam.farPlane <= cam.nearPlane)
        fail(v.contains("far") ? child(where, "far") : child(where, "near"),
             "far must be greater than near");
      if (v.contains("dof")) {
        if (cam.projection != Projection::Perspective)
          fail(child(where, "dof"), "depth of field needs a perspective view");
        view.dof = readDof(v["dof"], child(where, "dof"));
      }
      mScene.views.push_back(std::move(view));
    }
  }

  // A view's thin lens (ThinLens.h): {"focus": D, "fstop": N | "aperture": A, "sensor": h}.
  DofSetting readDof(const json& j, const std::string& where) const {
    expectObject(j, where);
    checkKeys(j, where, {"focus", "fstop", "aperture", "sensor"});
    if (!j.contains("focus")) fail(where, "missing \"focus\" (the in-focus distance)");
    if (j.contains("fstop") == j.contains("aperture"))
      fail(where, "expected exactly one of \"fstop\" and \"aperture\"");
    DofSetting dof;
    dof.focusDistance = number(j["focus"], child(where, "focus"));
    if (j.contains("fstop")) dof.fNumber = number(j["fstop"], child(where, "fstop"));
    if (j.contains("aperture"))
      dof.apertureDiameter = number(j["aperture"], child(where, "aperture"));
    if (j.contains("sensor")) dof.sensorHeight = number(j["sensor"], child(where, "sensor"));
    if (const std::string problem = validateDofSetting(dof); !problem.empty()) fail(where, problem);
    return dof;
  }

  fs::path mPath;
  fs::path mFolder;
  const DataPaths& mData;
  Scene mScene;
  std::map<std::string, uint32_t> mMaterialByName;
  std::map<std::string, int32_t> mTextureByPath;
  std::map<std::string, Part> mParts;
};

}  // namespace

Scene loadJsonScene(const fs::path& path, const DataPaths& data) {
  return JsonSceneLoader(path, data).load();
}

Scene loadSceneFile(const fs::path& path, const DataPaths& data) {
  if (lowerExtension(path) == ".json") return loadJsonScene(path, data);
  return loadMeshFile(path);
}

}  // namespace deepimage
