// The plain OBJ subset without assimp (ObjPlainParser.h). Assimp's OBJ importer builds a
// parse tree of objects, meshes and faces with allocations per face and per word; this reads
// the file once into flat arrays. What it accepts it must read as assimp does, so every
// number goes through assimp's fast_atoreal_move (its floats are not always the nearest to
// the text), and every rule below is one of assimp's for that subset; the rest declines.
#include "scene/loaders/ObjPlainParser.h"

#include <assimp/fast_atof.h>

#include <exception>
#include <map>
#include <set>

#include "deepimage/Error.h"
#include "scene/loaders/LoaderDetail.h"

namespace deepimage::detail {

namespace fs = std::filesystem;

namespace {

constexpr uint32_t kNoMaterial = ~0u;

inline bool isBlank(char c) {
  return c == ' ' || c == '\t';
}

// The line's words, split at spaces and tabs; false (decline) for what the subset leaves out:
// carriage returns, other control characters, leading blanks, trailing comments.
struct Line {
  std::string_view words[8];
  int count = 0;  // past 8: too many for any statement read here
};

bool splitLine(std::string_view line, Line& out) {
  out.count = 0;
  if (!line.empty() && isBlank(line.front())) return false;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isBlank(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !isBlank(line[i])) {
      const unsigned char c = static_cast<unsigned char>(line[i]);
      if (c < 0x20 || c == '#') return false;
      ++i;
    }
    if (i == start) break;
    if (out.count == 8) return false;
    out.words[out.count++] = line.substr(start, i - start);
  }
  return true;
}

// What fast_atoreal_move throws for a word that is no number (assimp's own exception type is
// not exported from its library).
struct NotANumber {
  template <typename... Parts>
  explicit NotANumber(Parts&&...) {}
};

// Assimp's float for a word, when the whole word is one number as assimp reads it.
bool readFloat(std::string_view word, float& value) {
  // strtoul10_64 gives 0 and stops short where the integer part (or the exponent) overflows:
  // leave such numbers to assimp. The fraction's digits past the 15th are skipped.
  size_t digits = 0;
  bool fraction = false;
  for (char c : word) {
    if (c == '.') fraction = true;
    if (c == 'e' || c == 'E') fraction = false;
    digits = (c >= '0' && c <= '9') ? digits + 1 : 0;
    if (digits > 18 && !fraction) return false;
  }
  try {
    const char* end = Assimp::fast_atoreal_move<float, NotANumber>(word.data(), value, true);
    return end == word.data() + word.size();
  } catch (const NotANumber&) {
    return false;
  }
}

// readFloat for the numbers of v, vt and vn, which assimp counts only where they begin with a
// digit or a sign (a vertex "v .5 1 2" has two numbers for it, and is dropped).
bool readCoordinate(std::string_view word, float& value) {
  const char c = word[0];
  return ((c >= '0' && c <= '9') || c == '-' || c == '+') && readFloat(word, value);
}

// A face corner's index (1-based, negative from the end) as a 0-based one.
bool readIndex(std::string_view text, size_t count, uint32_t& index) {
  bool negative = false;
  if (!text.empty() && (text[0] == '-' || text[0] == '+')) {
    negative = text[0] == '-';
    text.remove_prefix(1);
  }
  if (text.empty() || text.size() > 9) return false;
  int64_t value = 0;
  for (char c : text) {
    if (c < '0' || c > '9') return false;
    value = value * 10 + (c - '0');
  }
  if (value == 0) return false;
  if (negative) {
    if (value > int64_t(count)) return false;
    index = uint32_t(int64_t(count) - value);
  } else {
    index = uint32_t(value - 1);
  }
  return true;
}

template <typename Fn>
void forEachLine(std::string_view bytes, Fn&& fn) {
  size_t at = 0;
  while (at < bytes.size()) {
    size_t end = bytes.find('\n', at);
    if (end == std::string_view::npos) end = bytes.size();
    if (!fn(bytes.substr(at, end - at))) return;
    at = end + 1;
  }
}

// newmtl, Kd, d and map_Kd, and the statements whose values nothing here reads.
std::optional<std::vector<PlainObjMaterial>> readPlainMtl(const std::string& bytes) {
  static const std::set<std::string_view> kIgnored = {
      "Ka", "Ks", "Ke", "Tf", "Ns", "Ni", "illum", "map_Ka", "map_Ks", "map_Ns", "bump"};
  std::vector<PlainObjMaterial> materials(1);
  materials[0].name = "DefaultMaterial";
  std::set<std::string_view> names = {"DefaultMaterial"};
  bool ok = true;
  Line line;
  forEachLine(bytes, [&](std::string_view text) {
    if (text.empty() || text[0] == '#') return true;
    if (!splitLine(text, line)) return ok = false;
    if (line.count == 0) return true;
    const std::string_view kw = line.words[0];
    if (kw == "newmtl") {
      if (line.count != 2 || !names.insert(line.words[1]).second) return ok = false;
      materials.push_back({std::string(line.words[1])});
      return true;
    }
    if (materials.size() == 1) return ok = false;  // a statement before the first material
    PlainObjMaterial& m = materials.back();
    if (kw == "Kd") {
      if (line.count != 4) return ok = false;
      for (int c = 0; c < 3; ++c)
        if (!readFloat(line.words[1 + c], m.diffuse[c])) return ok = false;
    } else if (kw == "d") {
      if (line.count != 2 || !readFloat(line.words[1], m.opacity)) return ok = false;
    } else if (kw == "map_Kd") {
      if (line.count != 2 || line.words[1][0] == '-') return ok = false;
      m.diffuseTexture = std::string(line.words[1]);
    } else if (!kIgnored.count(kw)) {
      return ok = false;
    }
    return true;
  });
  if (!ok) return std::nullopt;
  return materials;
}

// A mesh as the file is read: its material and the corners' 0-based indices.
struct MeshCorners {
  std::string name;
  uint32_t material = kNoMaterial;
  std::vector<uint32_t> v, vt, vn;
};

}  // namespace

std::optional<PlainObj> readPlainObj(const fs::path& path, std::string_view bytes) {
  // The material library: exactly one, a regular file beside the OBJ (checkObjFile has refused
  // those outside the folder); a missing one is assimp's to warn about.
  std::optional<std::vector<PlainObjMaterial>> materials;
  std::map<std::string_view, uint32_t> materialIndex;
  std::string mtlBytes;
  Line line;
  int libraries = 0;
  bool ok = true;
  forEachLine(bytes, [&](std::string_view text) {
    if (text.substr(0, 7) != "mtllib " && text.substr(0, 7) != "mtllib\t") return true;
    if (++libraries > 1 || !splitLine(text, line) || line.count != 2) return ok = false;
    std::error_code ec;
    const fs::path file = path.parent_path() / std::string(line.words[1]);
    if (!fs::is_regular_file(file, ec)) return ok = false;
    try {
      mtlBytes = readFileBytes(file);
    } catch (const FileError&) {
      return ok = false;  // unreadable: assimp's to report as it does
    }
    return true;
  });
  if (!ok) return std::nullopt;
  materials = libraries ? readPlainMtl(mtlBytes)
                        : std::vector<PlainObjMaterial>{{std::string("DefaultMaterial")}};
  if (!materials) return std::nullopt;
  for (uint32_t i = 0; i < materials->size(); ++i) materialIndex[(*materials)[i].name] = i;

  std::vector<glm::vec3> positions, normals;
  std::vector<glm::vec2> uvs;
  std::vector<MeshCorners> meshes;
  std::set<std::string_view> objects;
  uint32_t currentMaterial = kNoMaterial;
  int form = -1;  // bit 0: corners give a texture coordinate, bit 1: a normal
  bool sawUsemtl = false, sawLibrary = libraries == 0;
  forEachLine(bytes, [&](std::string_view text) {
    if (text.empty()) return true;
    const char c0 = text[0];
    if (c0 == '#') return true;
    if (!splitLine(text, line) || line.count == 0) return ok = false;
    const std::string_view kw = line.words[0];
    if (kw == "v" || kw == "vn") {
      if (line.count != 4) return ok = false;
      glm::vec3 p;
      for (int c = 0; c < 3; ++c)
        if (!readCoordinate(line.words[1 + c], p[c])) return ok = false;
      (kw == "v" ? positions : normals).push_back(p);
    } else if (kw == "vt") {
      if (line.count != 3 && line.count != 4) return ok = false;
      glm::vec2 t;
      float w = 0.0f;
      if (!readCoordinate(line.words[1], t.x) || !readCoordinate(line.words[2], t.y) ||
          (line.count == 4 && !readCoordinate(line.words[3], w)))
        return ok = false;
      uvs.push_back(t);
    } else if (kw == "f") {
      // Triangles only (assimp's triangulation of polygons is its own), each in the one form
      // of the file's first face, into a mesh with a material.
      if (line.count != 4 || meshes.empty() || meshes.back().material == kNoMaterial)
        return ok = false;
      MeshCorners& mesh = meshes.back();
      for (int k = 1; k <= 3; ++k) {
        const std::string_view ref = line.words[k];
        const size_t s1 = ref.find('/');
        const size_t s2 = s1 == std::string_view::npos ? s1 : ref.find('/', s1 + 1);
        const bool hasVt = s1 != std::string_view::npos && s2 != s1 + 1;
        const bool hasVn = s2 != std::string_view::npos;
        const int f = (hasVt ? 1 : 0) | (hasVn ? 2 : 0);
        if (form < 0) form = f;
        if (f != form) return ok = false;
        uint32_t i = 0;
        if (!readIndex(ref.substr(0, s1), positions.size(), i)) return ok = false;
        mesh.v.push_back(i);
        if (hasVt) {
          const size_t end = hasVn ? s2 : ref.size();
          if (!readIndex(ref.substr(s1 + 1, end - s1 - 1), uvs.size(), i)) return ok = false;
          mesh.vt.push_back(i);
        }
        if (hasVn) {
          if (!readIndex(ref.substr(s2 + 1), normals.size(), i)) return ok = false;
          mesh.vn.push_back(i);
        }
      }
    } else if (kw == "o") {
      // A new object and its first mesh, named after it, with the current material; assimp
      // goes back to an object of the same name without a new mesh: declined.
      if (line.count != 2 || !objects.insert(line.words[1]).second) return ok = false;
      meshes.push_back({std::string(line.words[1]), currentMaterial});
    } else if (kw == "usemtl") {
      // Before the library assimp would make a material of that name: declined.
      if (line.count != 2 || meshes.empty() || !sawLibrary) return ok = false;
      const auto it = materialIndex.find(line.words[1]);
      if (it == materialIndex.end()) return ok = false;
      sawUsemtl = true;
      if (it->second == currentMaterial) return true;  // the same material: nothing changes
      currentMaterial = it->second;
      MeshCorners& mesh = meshes.back();
      // A mesh has one material: one with faces and another material gives way to a new
      // mesh, named after the material.
      if (mesh.material != kNoMaterial && mesh.material != currentMaterial && !mesh.v.empty())
        meshes.push_back({(*materials)[currentMaterial].name, currentMaterial});
      else
        mesh.material = currentMaterial;
    } else if (kw == "mtllib") {
      // Assimp reads the library here; its last material becomes the current one, and would
      // become that of a mesh already begun (declined).
      if (!meshes.empty()) return ok = false;
      sawLibrary = true;
      if (materials->size() > 1) currentMaterial = uint32_t(materials->size() - 1);
    } else {
      return ok = false;
    }
    return true;
  });
  if (!ok || !sawUsemtl) return std::nullopt;

  PlainObj out;
  out.materials = std::move(*materials);
  for (MeshCorners& m : meshes) {
    if (m.v.empty()) continue;
    PlainObjMesh mesh;
    mesh.name = std::move(m.name);
    mesh.material = m.material;
    mesh.positions.resize(m.v.size());
    for (size_t i = 0; i < m.v.size(); ++i) {
      if (m.v[i] >= positions.size()) return std::nullopt;
      mesh.positions[i] = positions[m.v[i]];
    }
    if (!m.vt.empty()) {
      mesh.uvs.resize(m.vt.size());
      for (size_t i = 0; i < m.vt.size(); ++i) {
        if (m.vt[i] >= uvs.size()) return std::nullopt;
        mesh.uvs[i] = uvs[m.vt[i]];
      }
    }
    if (!m.vn.empty()) {
      mesh.normals.resize(m.vn.size());
      for (size_t i = 0; i < m.vn.size(); ++i) {
        if (m.vn[i] >= normals.size()) return std::nullopt;
        mesh.normals[i] = normals[m.vn[i]];
      }
    }
    out.meshes.push_back(std::move(mesh));
  }
  if (out.meshes.empty()) return std::nullopt;
  return out;
}

}  // namespace deepimage::detail
