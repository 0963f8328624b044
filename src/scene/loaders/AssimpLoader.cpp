// Mesh files (OBJ/MTL, PLY, glTF/GLB) through assimp. Assimp is lenient with broken input and
// aborts the process on some of it, so each file first passes a structural check of our own
// (ObjCheck/PlyCheck/GltfCheck.cpp); what assimp returns is then checked again for the things
// the renderer relies on: triangles only, indices in range, finite positions.
#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <exception>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <system_error>

#include "deepimage/Error.h"
#include "deepimage/SceneLoader.h"
#include "deepimage/Srgb.h"
#include "scene/loaders/LoaderDetail.h"
#include "scene/loaders/MeshCache.h"
#include "scene/loaders/MeshNormals.h"
#include "scene/loaders/ObjPlainParser.h"

namespace deepimage {

namespace fs = std::filesystem;

namespace {

constexpr float kMissingGrey = 0.7f;

std::string lowerExtension(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

glm::mat4 toGlm(const aiMatrix4x4& m) {
  // assimp stores rows (a1..a4 is the first row); glm stores columns.
  return glm::mat4(m.a1, m.b1, m.c1, m.d1, m.a2, m.b2, m.c2, m.d2, m.a3, m.b3, m.c3, m.d3, m.a4,
                   m.b4, m.c4, m.d4);
}

// Printed now and kept in the record, so that a cached load prints it again.
void warn(detail::MeshLoadRecord& record, const fs::path& file, const std::string& message) {
  std::string line = "deepimage: warning: " + file.string() + ": " + message;
  std::cerr << line << "\n";
  record.warnings.push_back(std::move(line));
}

// The tokens after `keyword` on each line that starts with it (OBJ's mtllib).
std::vector<std::string> statementArguments(std::string_view bytes, std::string_view keyword) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at < bytes.size()) {
    size_t end = bytes.find('\n', at);
    if (end == std::string_view::npos) end = bytes.size();
    std::string_view line = bytes.substr(at, end - at);
    at = end + 1;
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.front())))
      line.remove_prefix(1);
    if (line.substr(0, keyword.size()) != keyword || line.size() == keyword.size() ||
        !std::isspace(static_cast<unsigned char>(line[keyword.size()])))
      continue;
    line.remove_prefix(keyword.size());
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back())))
      line.remove_suffix(1);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.front())))
      line.remove_prefix(1);
    out.emplace_back(line);
  }
  return out;
}

class MeshFileLoader {
 public:
  MeshFileLoader(const fs::path& path, detail::MeshLoadRecord& record)
      : mRecord(record),
        mPath(path),
        mFolder(path.parent_path()),
        mGltf(lowerExtension(path) == ".gltf" || lowerExtension(path) == ".glb"),
        mObj(lowerExtension(path) == ".obj") {}

  Scene load() {
    checkStructure();
    // The plain OBJ subset without assimp (the same scene, several times faster); the rest,
    // or every OBJ with DEEPIMAGE_OBJ_VIA_ASSIMP=1 (to compare), through assimp.
    if (mObj && !std::getenv("DEEPIMAGE_OBJ_VIA_ASSIMP"))
      if (std::optional<detail::PlainObj> plain = detail::readPlainObj(mPath, mBytes)) {
        mBytes = {};
        return loadPlain(*plain);
      }
    mBytes = {};
    Assimp::Importer importer;
    // Point and line primitives are kept (no SortByPType) so that they can be reported.
    // Missing normals are made here (MeshNormals.h), not by assimp's GenSmoothNormals, whose
    // sums follow the order of the faces.
    unsigned flags = aiProcess_Triangulate | aiProcess_ValidateDataStructure;
    const aiScene* ai = importer.ReadFile(mPath.string(), flags);
    if (!ai) fail(std::string("assimp: ") + importer.GetErrorString());
    if (ai->mFlags & AI_SCENE_FLAGS_INCOMPLETE) fail("assimp: the file is incomplete");
    if (!ai->mRootNode) fail("assimp: no scene graph");

    mScene.name = mPath.stem().string();
    convertMaterials(*ai);
    convertMeshes(*ai);
    walkNodes(*ai, *ai->mRootNode, glm::mat4(1.0f));
    if (mScene.triangleCount() == 0) fail("no triangles");
    mScene.views.push_back(mScene.framingView());
    return std::move(mScene);
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    throw FileError(mPath.string(), problem);
  }

  void checkStructure() {
    std::error_code ec;
    if (!fs::exists(mPath, ec)) fail("no such file");
    if (!fs::is_regular_file(mPath, ec)) fail("not a regular file");
    const std::string ext = lowerExtension(mPath);
    if (ext == ".gz")
      fail(
          "gzipped files are not read directly; decompress it first (gunzip; "
          "scripts/install-deps.sh does this for the Stanford dragon)");
    if (ext != ".obj" && ext != ".ply" && ext != ".gltf" && ext != ".glb")
      fail("unsupported extension '" + mPath.extension().string() +
           "' (expected .obj, .ply, .gltf or .glb; .json for scenes)");
    mBytes = detail::readFileBytes(mPath);
    const std::string& bytes = mBytes;
    if (bytes.empty()) fail("empty file");
    if (ext == ".obj") {
      prefetchTextures(bytes);
      detail::checkObjFile(mPath, bytes);
    }
    if (ext == ".ply") detail::checkPlyFile(mPath, bytes);
    if (ext == ".gltf" || ext == ".glb") detail::checkGltfFile(mPath, bytes, ext == ".glb");
    recordReferences(bytes, ext);
  }

  // The files besides textures that assimp reads for this one (the cache's inputs). A missing
  // material library is warned about by the OBJ check, which the cache cannot replay: such a
  // file is not cached.
  void recordReferences(const std::string& bytes, const std::string& ext) {
    std::error_code ec;
    if (ext == ".obj") {
      for (const std::string& name : statementArguments(bytes, "mtllib")) {
        const fs::path file = mFolder / name;
        if (fs::is_regular_file(file, ec))
          mRecord.inputs.push_back(file);
        else
          mRecord.cacheable = false;
      }
    }
    if (ext == ".gltf") {
      const nlohmann::json doc = nlohmann::json::parse(bytes, nullptr, false);
      for (const char* list : {"buffers", "images"}) {
        if (!doc.is_object() || !doc.contains(list) || !doc[list].is_array()) continue;
        for (const nlohmann::json& item : doc[list]) {
          if (!item.is_object() || !item.contains("uri") || !item["uri"].is_string()) continue;
          const std::string uri = item["uri"].get<std::string>();
          if (uri.rfind("data:", 0) == 0) continue;
          // Percent-escaped names are left to assimp; without knowing its file, do not cache.
          if (uri.find('%') != std::string::npos) mRecord.cacheable = false;
          const fs::path file = mFolder / uri;
          if (fs::is_regular_file(file, ec))
            mRecord.inputs.push_back(file);
          else
            mRecord.missing.push_back(file);
        }
      }
    }
  }

  // ---- materials and textures ----

  // The OBJ's textures start decoding (mip chains included) while the OBJ is checked and
  // parsed: the files its libraries name with map_Kd, resolved as textureFor will resolve
  // them, inside the folder. decodePendingTextures takes what matches; a texture it does not
  // ask for costs time, not a different scene.
  void prefetchTextures(const std::string& objBytes) {
    std::error_code ec;
    for (const std::string& library : statementArguments(objBytes, "mtllib")) {
      const fs::path mtl = mFolder / library;
      if (!fs::is_regular_file(mtl, ec) || !detail::isInsideFolder(mFolder, mtl)) continue;
      std::string mtlBytes;
      try {
        mtlBytes = detail::readFileBytes(mtl);
      } catch (const FileError&) {
        continue;  // the OBJ check and assimp report it
      }
      for (const std::string& reference : statementArguments(mtlBytes, "map_Kd")) {
        const fs::path file = resolveTexture(reference);
        if (file.empty() || !detail::isInsideFolder(mFolder, file) || mPrefetched.count(file))
          continue;
        PrefetchedTexture& slot = mPrefetchSlots.emplace_back();
        mPrefetched[file] = &slot;
        mPrefetch.group.run([&slot, file] {
          try {
            slot.texture = loadTexture(file);
          } catch (const FileError& e) {
            slot.problem = e.what();
          } catch (...) {
            slot.failure = std::current_exception();
          }
        });
      }
    }
  }

  // A material as a file gives it, before the rules of addMaterials.
  struct SourceMaterial {
    std::string name;
    glm::vec4 diffuse{1.0f};  // alpha: glTF's coverage
    float opacity = 1.0f;
    bool hasTexture = false;
    std::string texture;  // its name (assimp may give an empty one)
  };

  void convertMaterials(const aiScene& ai) {
    std::vector<SourceMaterial> sources;
    for (unsigned i = 0; i < ai.mNumMaterials; ++i) {
      const aiMaterial& m = *ai.mMaterials[i];
      SourceMaterial& src = sources.emplace_back();
      aiString name;
      src.name = m.Get(AI_MATKEY_NAME, name) == AI_SUCCESS ? name.C_Str() : "";
      // glTF's base colour factor and OBJ's Kd both arrive as the diffuse colour. Its alpha is
      // glTF's coverage, which assimp also reports as the opacity: count it once.
      aiColor4D diffuse(1.0f, 1.0f, 1.0f, 1.0f);
      if (m.Get(AI_MATKEY_BASE_COLOR, diffuse) != AI_SUCCESS)
        m.Get(AI_MATKEY_COLOR_DIFFUSE, diffuse);
      src.diffuse = glm::vec4(diffuse.r, diffuse.g, diffuse.b, diffuse.a);
      float opacity = diffuse.a;
      m.Get(AI_MATKEY_OPACITY, opacity);
      aiString alphaMode;
      if (m.Get("$mat.gltf.alphaMode", 0, 0, alphaMode) == AI_SUCCESS &&
          std::string(alphaMode.C_Str()) == "OPAQUE")
        opacity = 1.0f;  // glTF: alpha is ignored unless the material asks for blending
      src.opacity = opacity;
      aiString texPath;
      if (m.GetTexture(aiTextureType_DIFFUSE, 0, &texPath) == AI_SUCCESS ||
          m.GetTexture(aiTextureType_BASE_COLOR, 0, &texPath) == AI_SUCCESS) {
        src.hasTexture = true;
        src.texture = texPath.C_Str();
      }
    }
    addMaterials(sources, &ai);
  }

  void addMaterials(const std::vector<SourceMaterial>& sources, const aiScene* ai) {
    std::vector<unsigned> textureAlone;  // materials with colour 0 beside a texture
    for (unsigned i = 0; i < sources.size(); ++i) {
      const SourceMaterial& src = sources[i];
      Material mat;
      mat.name = src.name;
      if (mat.name.empty()) mat.name = "material" + std::to_string(i);
      mat.baseColor = glm::clamp(glm::vec4(glm::vec3(src.diffuse), 1.0f), 0.0f, 1.0f);
      // Material colours are sRGB here as everywhere (shading decodes them); glTF's factor is
      // linear by its specification, so it is encoded to come back as given.
      if (mGltf)
        for (int c = 0; c < 3; ++c)
          mat.baseColor[c] = float(linearToSrgb(double(mat.baseColor[c])));
      const float opacity = src.opacity;
      mat.opacity = std::isfinite(opacity) ? std::clamp(opacity, 0.0f, 1.0f) : 1.0f;
      if (src.hasTexture) {
        mat.diffuseTexture = textureFor(ai, src.texture, mat.name);
        if (glm::vec3(mat.baseColor) == glm::vec3(0.0f)) textureAlone.push_back(i);
      }
      mScene.materials.push_back(std::move(mat));
    }
    decodePendingTextures();
    // The texture is multiplied by the base colour. Some exporters (Crytek Sponza's Maya
    // export) write Kd 0 0 0 beside map_Kd meaning "the texture alone": read that as white,
    // or as light grey when the texture is missing so that the geometry stays visible.
    for (unsigned i : textureAlone) {
      Material& mat = mScene.materials[i];
      mat.baseColor = glm::vec4(glm::vec3(mat.diffuseTexture >= 0 ? 1.0f : kMissingGrey), 1);
    }
    if (mScene.materials.empty()) mScene.materials.push_back(Material{"default"});
  }

  // The texture files found by textureFor, decoded (and their mip chains built) in parallel
  // into the slots reserved for them; those that fail are dropped with a warning, in order.
  void decodePendingTextures() {
    mPrefetch.group.wait();
    std::vector<std::exception_ptr> failures(mPending.size());
    std::vector<std::string> problems(mPending.size());
    tbb::parallel_for(size_t(0), mPending.size(), [&](size_t i) {
      try {
        if (auto it = mPrefetched.find(mPending[i].path); it != mPrefetched.end()) {
          PrefetchedTexture& done = *it->second;
          if (done.failure) std::rethrow_exception(done.failure);
          if (!done.problem.empty()) {
            problems[i] = done.problem;
            return;
          }
          mScene.textures[mPending[i].slot] = std::move(done.texture);
          return;
        }
        mScene.textures[mPending[i].slot] = loadTexture(mPending[i].path);
      } catch (const FileError& e) {
        problems[i] = e.what();
      } catch (...) {
        failures[i] = std::current_exception();
      }
    });
    for (const std::exception_ptr& f : failures)
      if (f) std::rethrow_exception(f);
    std::vector<int32_t> remap(mScene.textures.size());
    std::vector<bool> failed(mScene.textures.size(), false);
    for (size_t i = 0; i < mPending.size(); ++i) {
      if (problems[i].empty()) continue;
      failed[mPending[i].slot] = true;
      warn(
          mRecord, mPath,
          "texture of material '" + printable(mPending[i].material) + "' unusable: " + problems[i]);
    }
    std::vector<Texture> kept;
    for (size_t t = 0; t < mScene.textures.size(); ++t) {
      remap[t] = failed[t] ? -1 : int32_t(kept.size());
      if (!failed[t]) kept.push_back(std::move(mScene.textures[t]));
    }
    mScene.textures = std::move(kept);
    for (Material& m : mScene.materials)
      if (m.diffuseTexture >= 0) m.diffuseTexture = remap[size_t(m.diffuseTexture)];
    mPending.clear();
  }

  // Each texture is decoded once per file however many materials use it.
  int32_t textureFor(const aiScene* ai, const std::string& reference, const std::string& material) {
    if (reference.empty()) return -1;
    if (const aiTexture* embedded = ai ? ai->GetEmbeddedTexture(reference.c_str()) : nullptr)
      return embeddedTexture(*embedded, reference);

    fs::path resolved = resolveTexture(reference);
    if (!resolved.empty()) detail::checkInsideFolder(mPath, resolved, "texture");
    recordTexture(reference, resolved);
    // By file identity, so a texture under two names (hard links, "a/../b") loads once.
    const std::string key = resolved.empty() ? "?" + reference : detail::fileIdentity(resolved);
    if (auto it = mTextureByPath.find(key); it != mTextureByPath.end()) return it->second;
    int32_t index = -1;
    if (resolved.empty()) {
      warn(mRecord, mPath,
           "texture '" + printable(reference) + "' of material '" + printable(material) +
               "' not found; the material renders untextured");
    } else {
      // A slot now, the pixels by decodePendingTextures.
      index = static_cast<int32_t>(mScene.textures.size());
      mScene.textures.emplace_back();
      mPending.push_back({size_t(index), resolved, material});
    }
    mTextureByPath[key] = index;
    return index;
  }

  // Relative to the mesh file; Windows separators and folders that were not shipped are common
  // in real assets, so fall back to the bare file name beside the mesh.
  fs::path resolveTexture(std::string reference) const {
    std::replace(reference.begin(), reference.end(), '\\', '/');
    std::error_code ec;
    const fs::path given(reference);
    const fs::path candidates[] = {given.is_absolute() ? given : mFolder / given,
                                   mFolder / given.filename()};
    for (const fs::path& c : candidates)
      if (fs::is_regular_file(c, ec)) return c.lexically_normal();
    return {};
  }

  // The cache's view of a texture lookup: the file used, and every candidate before it that
  // was absent (so that a texture appearing later invalidates the entry).
  void recordTexture(std::string reference, const fs::path& resolved) {
    std::replace(reference.begin(), reference.end(), '\\', '/');
    const fs::path given(reference);
    const fs::path candidates[] = {given.is_absolute() ? given : mFolder / given,
                                   mFolder / given.filename()};
    for (const fs::path& c : candidates) {
      if (!resolved.empty() && c.lexically_normal() == resolved) {
        mRecord.inputs.push_back(resolved);
        return;
      }
      mRecord.missing.push_back(c);
    }
  }

  int32_t embeddedTexture(const aiTexture& tex, const std::string& reference) {
    const std::string key = "*embedded:" + reference;
    if (auto it = mTextureByPath.find(key); it != mTextureByPath.end()) return it->second;
    int32_t index = -1;
    const std::string name = mPath.string() + ":" + reference;
    try {
      if (tex.mHeight == 0) {
        // Compressed (PNG/JPEG bytes), mWidth is the byte count.
        mScene.textures.push_back(
            detail::decodeTexture(name, reinterpret_cast<const uint8_t*>(tex.pcData), tex.mWidth));
      } else {
        std::vector<uint8_t> rgba(static_cast<size_t>(tex.mWidth) * tex.mHeight * 4);
        for (size_t i = 0; i < static_cast<size_t>(tex.mWidth) * tex.mHeight; ++i) {
          const aiTexel& t = tex.pcData[i];
          rgba[i * 4 + 0] = t.r;
          rgba[i * 4 + 1] = t.g;
          rgba[i * 4 + 2] = t.b;
          rgba[i * 4 + 3] = t.a;
        }
        mScene.textures.emplace_back(name, static_cast<int>(tex.mWidth),
                                     static_cast<int>(tex.mHeight), std::move(rgba));
      }
      index = static_cast<int32_t>(mScene.textures.size() - 1);
    } catch (const Error& e) {
      warn(mRecord, mPath, std::string("embedded texture unusable: ") + e.what());
    }
    mTextureByPath[key] = index;
    return index;
  }

  // ---- meshes and instances ----

  void convertMeshes(const aiScene& ai) {
    for (unsigned i = 0; i < ai.mNumMeshes; ++i) {
      const aiMesh& src = *ai.mMeshes[i];
      const std::string where =
          "mesh " + std::to_string(i) +
          (src.mName.length ? " '" + printable(src.mName.C_Str(), 80) + "'" : std::string());
      Mesh mesh;
      mesh.name = src.mName.length ? src.mName.C_Str() : mScene.name + std::to_string(i);
      mesh.material =
          std::min(src.mMaterialIndex, static_cast<unsigned>(mScene.materials.size() - 1));
      mesh.positions.resize(src.mNumVertices);
      for (unsigned v = 0; v < src.mNumVertices; ++v) {
        const aiVector3D& p = src.mVertices[v];
        mesh.positions[v] = glm::vec3(p.x, p.y, p.z);
      }
      if (src.mNormals) {
        mesh.normals.resize(src.mNumVertices);
        for (unsigned v = 0; v < src.mNumVertices; ++v) {
          const aiVector3D& n = src.mNormals[v];
          mesh.normals[v] = glm::vec3(n.x, n.y, n.z);
        }
      }
      if (src.HasTextureCoords(0)) {
        mesh.uvs.resize(src.mNumVertices);
        for (unsigned v = 0; v < src.mNumVertices; ++v) {
          const aiVector3D& t = src.mTextureCoords[0][v];
          mesh.uvs[v] = glm::vec2(t.x, t.y);
        }
      }
      checkAttributes(mesh, where);
      size_t notTriangles = 0;
      mesh.indices.reserve(static_cast<size_t>(src.mNumFaces) * 3);
      for (unsigned f = 0; f < src.mNumFaces; ++f) {
        const aiFace& face = src.mFaces[f];
        if (face.mNumIndices != 3) {
          ++notTriangles;
          continue;
        }
        for (unsigned k = 0; k < 3; ++k) {
          if (face.mIndices[k] >= src.mNumVertices)
            fail(where + ": face " + std::to_string(f) + " has vertex index " +
                 std::to_string(face.mIndices[k]) + " out of range (" +
                 std::to_string(src.mNumVertices) + " vertices)");
          mesh.indices.push_back(face.mIndices[k]);
        }
      }
      if (notTriangles)
        fail(where + ": " + std::to_string(notTriangles) +
             " faces with fewer than 3 vertices (points or lines); only triangles render");
      finishMesh(mesh, src.mNormals != nullptr);
      mScene.meshes.push_back(std::move(mesh));
    }
  }

  // Positions must be finite; zero or NaN normals (degenerate triangles) become +z, for the
  // flat fallback; non-finite uvs become 0.
  void checkAttributes(Mesh& mesh, const std::string& where) const {
    for (size_t v = 0; v < mesh.positions.size(); ++v) {
      const glm::vec3& p = mesh.positions[v];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
        fail(where + ": vertex " + std::to_string(v) + " has a non-finite position");
    }
    for (glm::vec3& n : mesh.normals) {
      const float len = glm::length(n);
      n = (std::isfinite(len) && len > 0.0f) ? n / len : glm::vec3(0, 0, 1);
    }
    for (glm::vec2& t : mesh.uvs)
      if (!std::isfinite(t.x) || !std::isfinite(t.y)) t = glm::vec2(0.0f);
  }

  // Assimp's OBJ reader gives every face corner its own vertex; PLY and glTF are indexed
  // already (joining cost seconds on the 871k-triangle dragon for nothing).
  void finishMesh(Mesh& mesh, bool hadNormals) const {
    if (mObj) detail::weldIdenticalVertices(mesh);
    if (!hadNormals) detail::generateNormals(mesh);
  }

  // ---- the plain OBJ subset (ObjPlainParser.h) ----

  Scene loadPlain(detail::PlainObj& plain) {
    mScene.name = mPath.stem().string();
    std::vector<SourceMaterial> sources;
    for (const detail::PlainObjMaterial& m : plain.materials)
      sources.push_back({m.name, glm::vec4(m.diffuse, 1.0f), m.opacity, !m.diffuseTexture.empty(),
                         m.diffuseTexture});
    addMaterials(sources, nullptr);
    mScene.meshes.resize(plain.meshes.size());
    // Each mesh on its own: the checks, the weld and (without normals) their generation.
    std::vector<std::exception_ptr> failures(plain.meshes.size());
    tbb::parallel_for(size_t(0), plain.meshes.size(), [&](size_t i) {
      try {
        detail::PlainObjMesh& src = plain.meshes[i];
        Mesh& mesh = mScene.meshes[i];
        mesh.name = std::move(src.name);
        mesh.material = std::min(src.material, static_cast<uint32_t>(mScene.materials.size() - 1));
        mesh.positions = std::move(src.positions);
        mesh.normals = std::move(src.normals);
        mesh.uvs = std::move(src.uvs);
        const bool hadNormals = !mesh.normals.empty();
        mesh.indices.resize(mesh.positions.size());
        for (size_t k = 0; k < mesh.indices.size(); ++k) mesh.indices[k] = uint32_t(k);
        checkAttributes(mesh, "mesh " + std::to_string(i) + " '" + printable(mesh.name, 80) + "'");
        finishMesh(mesh, hadNormals);
      } catch (...) {
        failures[i] = std::current_exception();
      }
    });
    for (const std::exception_ptr& f : failures)
      if (f) std::rethrow_exception(f);
    for (uint32_t i = 0; i < mScene.meshes.size(); ++i) {
      if (!detail::placesFinitely(mScene.meshes[i], glm::mat4(1.0f)))
        fail("node '" + printable(mScene.meshes[i].name, 80) +
             "': its transform takes the mesh's positions out of the float range");
      mScene.instances.push_back({i, glm::mat4(1.0f), std::nullopt});
    }
    if (mScene.triangleCount() == 0) fail("no triangles");
    mScene.views.push_back(mScene.framingView());
    return std::move(mScene);
  }

  void walkNodes(const aiScene& ai, const aiNode& node, const glm::mat4& parent) {
    const glm::mat4 world = parent * toGlm(node.mTransformation);
    for (unsigned i = 0; i < node.mNumMeshes; ++i) {
      if (node.mMeshes[i] >= ai.mNumMeshes)
        fail("node '" + printable(node.mName.C_Str(), 80) + "' refers to a missing mesh");
      if (mScene.meshes[node.mMeshes[i]].indices.empty()) continue;
      if (!detail::placesFinitely(mScene.meshes[node.mMeshes[i]], world))
        fail("node '" + printable(node.mName.C_Str(), 80) +
             "': its transform takes the mesh's positions out of the float range");
      mScene.instances.push_back({node.mMeshes[i], world, std::nullopt});
    }
    for (unsigned c = 0; c < node.mNumChildren; ++c) walkNodes(ai, *node.mChildren[c], world);
  }

  detail::MeshLoadRecord& mRecord;
  fs::path mPath;
  fs::path mFolder;
  bool mGltf;
  bool mObj;
  std::string mBytes;  // the file, from checkStructure until it is parsed
  Scene mScene;
  std::map<std::string, int32_t> mTextureByPath;
  struct PendingTexture {
    size_t slot;  // in mScene.textures
    fs::path path;
    std::string material;  // the first to use it, for a warning
  };
  std::vector<PendingTexture> mPending;
  struct PrefetchedTexture {
    Texture texture;
    std::string problem;  // a FileError's message
    std::exception_ptr failure;
  };
  std::deque<PrefetchedTexture> mPrefetchSlots;  // stable while the tasks fill them
  std::map<fs::path, PrefetchedTexture*> mPrefetched;
  // Declared last, so destroyed first: a load that fails early waits for its tasks.
  struct WaitingGroup {
    tbb::task_group group;
    ~WaitingGroup() {
      group.cancel();
      try {
        group.wait();
      } catch (...) {
      }
    }
  } mPrefetch;
};

}  // namespace

Scene loadMeshFile(const fs::path& path) {
  return detail::loadMeshFileCached(
      path, [&](detail::MeshLoadRecord& record) { return MeshFileLoader(path, record).load(); });
}

}  // namespace deepimage
