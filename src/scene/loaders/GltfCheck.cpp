// Structural check of a glTF 2.0 file (.gltf JSON or .glb container) before assimp reads it.
// Assimp reports a truncated JSON file as "no suitable reader found", and it silently drops
// triangles whose indices point past the vertex data. This pass gives a parse error with line
// and column, checks the GLB container, that every buffer is present and long enough, that
// views and accessors fit, and that triangle indices are in range.
#include <algorithm>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "deepimage/Error.h"
#include "scene/loaders/LoaderDetail.h"

namespace deepimage::detail {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;

// Past these a glTF file is refused before assimp reads it: node instances after expanding
// shared children, and the triangles they place. (The power plant, 12.7M triangles, is far under.)
constexpr uint64_t kMaxInstancedNodes = uint64_t(1) << 20;
constexpr uint64_t kMaxInstancedTriangles = uint64_t(1) << 28;
constexpr int kMaxNodeDepth = 1000;

uint32_t readU32(std::string_view bytes, size_t at) {
  uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<uint8_t>(bytes[at + k]);
  return v;
}

int base64Value(char c) {
  if (c >= 'A' && c <= 'Z') return c - 'A';
  if (c >= 'a' && c <= 'z') return c - 'a' + 26;
  if (c >= '0' && c <= '9') return c - '0' + 52;
  if (c == '+' || c == '-') return 62;
  if (c == '/' || c == '_') return 63;
  return -1;
}

// Decodes base64 (standard or URL alphabet, optional padding); false on a bad character.
bool decodeBase64(std::string_view in, std::string& out) {
  out.clear();
  out.reserve(in.size() / 4 * 3);
  uint32_t acc = 0;
  int bits = 0;
  for (char c : in) {
    if (c == '=') break;
    const int v = base64Value(c);
    if (v < 0) return false;
    acc = (acc << 6) | static_cast<uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xFF));
    }
  }
  return true;
}

std::string percentDecode(std::string_view s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size()) {
      const auto hex = [](char c) {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
      };
      const int hi = hex(s[i + 1]), lo = hex(s[i + 2]);
      if (hi >= 0 && lo >= 0) {
        out.push_back(static_cast<char>(hi * 16 + lo));
        i += 2;
        continue;
      }
    }
    out.push_back(s[i]);
  }
  return out;
}

size_t componentSize(uint64_t componentType) {
  switch (componentType) {
    case 5120:
    case 5121: return 1;
    case 5122:
    case 5123: return 2;
    case 5125:
    case 5126: return 4;
    default: return 0;
  }
}

size_t componentCount(const std::string& type) {
  if (type == "SCALAR") return 1;
  if (type == "VEC2") return 2;
  if (type == "VEC3") return 3;
  if (type == "VEC4" || type == "MAT2") return 4;
  if (type == "MAT3") return 9;
  if (type == "MAT4") return 16;
  return 0;
}

class GltfChecker {
 public:
  GltfChecker(const fs::path& path, std::string_view bytes, bool binary)
      : mPath(path), mBytes(bytes), mBinary(binary) {}

  void run() {
    try {
      check();
    } catch (const json::exception& e) {
      // A value of an unexpected type that a check below did not foresee: still the file's error.
      fail(std::string("unexpected JSON: ") + e.what());
    }
  }

 private:
  void check() {
    std::string_view jsonText = mBytes;
    if (mBinary) jsonText = parseGlbContainer();
    parseJson(jsonText);
    if (!mRoot.is_object()) fail("the top level is not a JSON object");
    if (!mRoot.contains("asset") || !mRoot["asset"].is_object() ||
        !mRoot["asset"].contains("version") || !mRoot["asset"]["version"].is_string())
      fail("no asset.version: not a glTF file");
    const std::string version = mRoot["asset"]["version"].get<std::string>();
    // glTF 1.0 has a different layout; assimp's own checks are all it gets.
    if (version.empty() || version[0] != '2') return;
    loadBuffers();
    checkBufferViews();
    checkAccessors();
    checkMeshes();
    checkNodes();
    checkInstancing();
  }

  [[noreturn]] void fail(const std::string& problem) const {
    throw FileError(mPath.string(), problem);
  }

  // ---- container and JSON ----

  std::string_view parseGlbContainer() {
    if (mBytes.size() < 12)
      fail("truncated GLB: " + std::to_string(mBytes.size()) +
           " bytes is shorter than the 12-byte header");
    if (readU32(mBytes, 0) != kGlbMagic) fail("not a GLB file (bad magic number)");
    const uint32_t version = readU32(mBytes, 4);
    if (version != 2) fail("GLB version " + std::to_string(version) + " (only 2 is supported)");
    const uint32_t length = readU32(mBytes, 8);
    if (length != mBytes.size())
      fail(std::string(length > mBytes.size() ? "truncated GLB: " : "GLB: ") + "the header says " +
           std::to_string(length) + " bytes, the file has " + std::to_string(mBytes.size()));
    if (mBytes.size() < 20) fail("truncated GLB: no JSON chunk");
    const uint32_t jsonLength = readU32(mBytes, 12);
    if (readU32(mBytes, 16) != kChunkJson) fail("GLB: the first chunk is not JSON");
    if (jsonLength > mBytes.size() - 20) fail("truncated GLB: the JSON chunk runs past the end");
    const std::string_view jsonText = mBytes.substr(20, jsonLength);
    size_t at = 20 + ((jsonLength + 3) & ~size_t{3});
    if (at + 8 <= mBytes.size()) {
      const uint32_t binLength = readU32(mBytes, at);
      if (readU32(mBytes, at + 4) == kChunkBin) {
        if (binLength > mBytes.size() - at - 8)
          fail("truncated GLB: the binary chunk runs past the end");
        mGlbBin = mBytes.substr(at + 8, binLength);
        mHasGlbBin = true;
      }
    }
    return jsonText;
  }

  void parseJson(std::string_view text) {
    std::string lastKey;
    // Remembers the last key, to say where a number too large for a double was.
    const json::parser_callback_t track = [&lastKey](int, json::parse_event_t event, json& j) {
      if (event == json::parse_event_t::key && j.is_string()) lastKey = j.get<std::string>();
      return true;
    };
    try {
      mRoot = json::parse(text.begin(), text.end(), track);
    } catch (const json::parse_error& e) {
      fail(describeJsonError(text, e.byte, e.what()));
    } catch (const json::exception& e) {
      fail((lastKey.empty() ? "" : "\"" + printable(lastKey, 64) + "\": ") +
           "a number out of range (" + e.what() + ")");
    }
  }

  // ---- typed access with JSON paths in the messages ----

  const json& array(const char* key) {
    static const json kEmpty = json::array();
    if (!mRoot.contains(key)) return kEmpty;
    if (!mRoot[key].is_array()) fail(std::string(key) + ": expected an array");
    return mRoot[key];
  }

  uint64_t uintField(const json& obj, const char* key, const std::string& where,
                     std::optional<uint64_t> fallback = std::nullopt) const {
    if (!obj.is_object()) fail(where + ": expected an object");
    if (!obj.contains(key)) {
      if (fallback) return *fallback;
      fail(where + "." + key + ": missing");
    }
    const json& v = obj[key];
    if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<int64_t>() >= 0))
      fail(where + "." + key + ": expected a non-negative integer");
    return v.get<uint64_t>();
  }

  uint64_t indexInto(const json& obj, const char* key, const std::string& where,
                     const char* arrayName) {
    const uint64_t i = uintField(obj, key, where);
    if (i >= array(arrayName).size())
      fail(where + "." + key + ": " + std::to_string(i) + " is out of range (" +
           std::to_string(array(arrayName).size()) + " " + arrayName + ")");
    return i;
  }

  // ---- buffers, views, accessors ----

  void loadBuffers() {
    const json& buffers = array("buffers");
    mBuffers.resize(buffers.size());
    for (size_t i = 0; i < buffers.size(); ++i) {
      const std::string where = "buffers[" + std::to_string(i) + "]";
      const uint64_t byteLength = uintField(buffers[i], "byteLength", where);
      std::string_view data;
      if (!buffers[i].contains("uri")) {
        if (!mHasGlbBin || i != 0) fail(where + ": no uri and no GLB binary chunk to refer to");
        data = mGlbBin;
      } else {
        if (!buffers[i]["uri"].is_string()) fail(where + ".uri: expected a string");
        const std::string uri = buffers[i]["uri"].get<std::string>();
        if (uri.rfind("data:", 0) == 0) {
          const size_t comma = uri.find(',');
          if (comma == std::string::npos ||
              uri.substr(0, comma).find(";base64") == std::string::npos)
            fail(where + ".uri: only base64 data URIs are supported");
          if (!decodeBase64(std::string_view(uri).substr(comma + 1), mBuffers[i]))
            fail(where + ".uri: invalid base64 data");
        } else {
          const fs::path file = mPath.parent_path() / percentDecode(uri);
          std::error_code ec;
          if (!fs::exists(file, ec))
            fail(where + ": buffer file '" + printable(uri) + "' not found (looked for " +
                 printable(file.string()) + ")");
          checkInsideFolder(mPath, file, where + ": buffer file");
          mBuffers[i] = readFileBytes(file);
        }
        data = mBuffers[i];
      }
      if (data.size() < byteLength)
        fail(where + ": byteLength is " + std::to_string(byteLength) + " but only " +
             std::to_string(data.size()) + " bytes are present (truncated buffer)");
      mBufferData.push_back(data.substr(0, byteLength));
    }
  }

  void checkBufferViews() {
    const json& views = array("bufferViews");
    for (size_t i = 0; i < views.size(); ++i) {
      const std::string where = "bufferViews[" + std::to_string(i) + "]";
      const uint64_t buffer = indexInto(views[i], "buffer", where, "buffers");
      const uint64_t offset = uintField(views[i], "byteOffset", where, 0);
      const uint64_t length = uintField(views[i], "byteLength", where);
      const uint64_t size = mBufferData[buffer].size();
      if (offset > size || length > size - offset)
        fail(where + ": bytes " + std::to_string(offset) + ".." + std::to_string(offset + length) +
             " lie outside buffer " + std::to_string(buffer) + " (" + std::to_string(size) +
             " bytes)");
    }
  }

  void checkAccessors() {
    const json& accessors = array("accessors");
    const json& views = array("bufferViews");
    for (size_t i = 0; i < accessors.size(); ++i) {
      const std::string where = "accessors[" + std::to_string(i) + "]";
      const json& a = accessors[i];
      const size_t compSize = componentSize(uintField(a, "componentType", where));
      if (compSize == 0) fail(where + ".componentType: not a glTF component type");
      if (!a.contains("type") || !a["type"].is_string() ||
          componentCount(a["type"].get<std::string>()) == 0)
        fail(where + ".type: expected SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3 or MAT4");
      const uint64_t count = uintField(a, "count", where);
      if (!a.contains("bufferView")) continue;  // all zeros (or sparse): nothing to read
      const uint64_t view = indexInto(a, "bufferView", where, "bufferViews");
      const uint64_t offset = uintField(a, "byteOffset", where, 0);
      const uint64_t elemSize = compSize * componentCount(a["type"].get<std::string>());
      const uint64_t stride = uintField(views[view], "byteStride", "bufferViews", elemSize);
      const uint64_t viewLength = uintField(views[view], "byteLength", "bufferViews");
      // Written to avoid overflow: offset + (count - 1) * stride + elemSize <= viewLength.
      const bool fits =
          count == 0 || (offset <= viewLength && elemSize <= viewLength - offset &&
                         (stride == 0 || count - 1 <= (viewLength - offset - elemSize) / stride));
      if (!fits)
        fail(where + ": " + std::to_string(count) + " elements of " + std::to_string(elemSize) +
             " bytes do not fit bufferView " + std::to_string(view) + " (" +
             std::to_string(viewLength) + " bytes)");
    }
  }

  // ---- meshes ----

  uint64_t accessorCount(uint64_t accessor) {
    return array("accessors")[accessor]["count"].get<uint64_t>();
  }

  // Reads index `k` of an index accessor already checked to fit its view.
  uint64_t readIndex(uint64_t accessor, uint64_t k) {
    const json& a = array("accessors")[accessor];
    const json& v = array("bufferViews")[a["bufferView"].get<uint64_t>()];
    const size_t size = componentSize(a["componentType"].get<uint64_t>());
    const uint64_t stride = v.contains("byteStride") ? v["byteStride"].get<uint64_t>() : size;
    const uint64_t at =
        v.value("byteOffset", uint64_t{0}) + a.value("byteOffset", uint64_t{0}) + k * stride;
    const std::string_view data = mBufferData[v["buffer"].get<uint64_t>()];
    uint64_t value = 0;
    for (size_t b = size; b-- > 0;) value = (value << 8) | static_cast<uint8_t>(data[at + b]);
    return value;
  }

  void checkMeshes() {
    const json& meshes = array("meshes");
    for (size_t m = 0; m < meshes.size(); ++m) {
      const std::string meshWhere = "meshes[" + std::to_string(m) + "]";
      if (!meshes[m].is_object() || !meshes[m].contains("primitives") ||
          !meshes[m]["primitives"].is_array())
        fail(meshWhere + ": no primitives array");
      const json& prims = meshes[m]["primitives"];
      mMeshTriangles.push_back(0);
      const auto addTriangles = [&](uint64_t mode, uint64_t count) {
        mMeshTriangles.back() += mode == 4 ? count / 3 : count - 2;
      };
      for (size_t p = 0; p < prims.size(); ++p) {
        const std::string where = meshWhere + ".primitives[" + std::to_string(p) + "]";
        const uint64_t mode = uintField(prims[p], "mode", where, 4);
        if (mode <= 3)
          fail(where + ": mode " + std::to_string(mode) + (mode == 0 ? " (points)" : " (lines)") +
               ": only triangles can be rendered");
        if (mode > 6) fail(where + ".mode: " + std::to_string(mode) + " is not a glTF mode");
        if (!prims[p].contains("attributes") || !prims[p]["attributes"].is_object())
          fail(where + ": no attributes");
        const uint64_t position =
            indexInto(prims[p]["attributes"], "POSITION", where + ".attributes", "accessors");
        const uint64_t vertexCount = accessorCount(position);
        if (!prims[p].contains("indices")) {
          if (mode == 4 ? vertexCount % 3 != 0 || vertexCount == 0 : vertexCount < 3)
            fail(where + ": " + std::to_string(vertexCount) +
                 " vertices do not make whole triangles");
          addTriangles(mode, vertexCount);
          continue;
        }
        const uint64_t indices = indexInto(prims[p], "indices", where, "accessors");
        const json& a = array("accessors")[indices];
        const uint64_t count = a["count"].get<uint64_t>();
        if (mode == 4 ? count % 3 != 0 || count == 0 : count < 3)
          fail(where + ": " + std::to_string(count) + " indices do not make whole triangles");
        addTriangles(mode, count);
        const uint64_t type = a["componentType"].get<uint64_t>();
        if (type != 5121 && type != 5123 && type != 5125)
          fail(where + ": indices must be unsigned bytes, shorts or ints");
        if (!a.contains("bufferView") || a.contains("sparse")) continue;
        for (uint64_t k = 0; k < count; ++k) {
          const uint64_t index = readIndex(indices, k);
          if (index >= vertexCount)
            fail(where + ": index " + std::to_string(k) + " is " + std::to_string(index) +
                 ", out of range (" + std::to_string(vertexCount) + " vertices)");
        }
      }
    }
  }

  void checkNodes() {
    const json& nodes = array("nodes");
    for (size_t i = 0; i < nodes.size(); ++i) {
      const std::string where = "nodes[" + std::to_string(i) + "]";
      if (!nodes[i].is_object()) fail(where + ": expected an object");
      if (nodes[i].contains("mesh")) indexInto(nodes[i], "mesh", where, "meshes");
      if (!nodes[i].contains("children")) continue;
      const json& children = nodes[i]["children"];
      if (!children.is_array()) fail(where + ".children: expected an array");
      for (size_t c = 0; c < children.size(); ++c) {
        if (!children[c].is_number_unsigned() || children[c].get<uint64_t>() >= nodes.size())
          fail(where + ".children[" + std::to_string(c) + "]: not a node index");
      }
    }
    const json& scenes = array("scenes");
    for (size_t i = 0; i < scenes.size(); ++i) {
      if (!scenes[i].is_object() || !scenes[i].contains("nodes")) continue;
      const json& roots = scenes[i]["nodes"];
      if (!roots.is_array()) fail("scenes[" + std::to_string(i) + "].nodes: expected an array");
      for (size_t r = 0; r < roots.size(); ++r)
        if (!roots[r].is_number_unsigned() || roots[r].get<uint64_t>() >= nodes.size())
          fail("scenes[" + std::to_string(i) + "].nodes[" + std::to_string(r) +
               "]: not a node index");
    }
  }

  // A node listed as the child of several nodes (or twice by one) is expanded by assimp once per
  // path to it: 1 KB of nodes that each list the next twice is 2^depth copies. Count the copies
  // and their triangles before assimp expands anything; refuse cycles, which never end.
  void checkInstancing() {
    const json& nodes = array("nodes");
    std::vector<uint8_t> state(nodes.size(), 0);  // 0 new, 1 on the current path, 2 counted
    std::vector<double> copies(nodes.size(), 0.0), triangles(nodes.size(), 0.0);
    std::vector<int> height(nodes.size(), 0);
    const auto visit = [&](auto&& self, size_t n, int depth) -> void {
      if (state[n] == 2) return;
      if (state[n] == 1) fail("nodes[" + std::to_string(n) + "] is its own descendant (a cycle)");
      // Assimp walks the hierarchy recursively, as this does: bound the depth for both.
      if (depth > kMaxNodeDepth)
        fail("the node hierarchy is deeper than " + std::to_string(kMaxNodeDepth) + " levels");
      state[n] = 1;
      double c = 1.0, t = 0.0;
      if (nodes[n].contains("mesh")) t = double(mMeshTriangles[nodes[n]["mesh"].get<size_t>()]);
      if (nodes[n].contains("children"))
        for (const json& child : nodes[n]["children"]) {
          const size_t k = child.get<size_t>();
          self(self, k, depth + 1);
          c += copies[k];
          t += triangles[k];
          height[n] = std::max(height[n], height[k] + 1);
        }
      if (height[n] > kMaxNodeDepth)
        fail("the node hierarchy is deeper than " + std::to_string(kMaxNodeDepth) + " levels");
      copies[n] = c;
      triangles[n] = t;
      state[n] = 2;
    };
    double totalCopies = 0.0, totalTriangles = 0.0;
    const json& scenes = array("scenes");
    std::vector<size_t> roots;
    for (const json& scene : scenes)
      if (scene.is_object() && scene.contains("nodes"))
        for (const json& r : scene["nodes"]) roots.push_back(r.get<size_t>());
    if (scenes.empty()) {  // no scenes: every node without a parent is a root
      std::vector<bool> hasParent(nodes.size(), false);
      for (const json& node : nodes)
        if (node.contains("children"))
          for (const json& child : node["children"]) hasParent[child.get<size_t>()] = true;
      for (size_t n = 0; n < nodes.size(); ++n)
        if (!hasParent[n]) roots.push_back(n);
    }
    for (size_t n = 0; n < nodes.size(); ++n) visit(visit, n, 0);
    for (size_t r : roots) {
      totalCopies += copies[r];
      totalTriangles += triangles[r];
    }
    if (totalCopies > double(kMaxInstancedNodes) || totalTriangles > double(kMaxInstancedTriangles))
      fail("the node hierarchy expands to " + approx(totalCopies) + " node instances and " +
           approx(totalTriangles) + " triangles (nodes shared by several parents are copied " +
           "for each); the limits are " + std::to_string(kMaxInstancedNodes) + " and " +
           std::to_string(kMaxInstancedTriangles));
  }

  static std::string approx(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, v < 1e15 ? "%.0f" : "%.3g", v);
    return buf;
  }

  fs::path mPath;
  std::string_view mBytes;
  bool mBinary;
  json mRoot;
  std::string_view mGlbBin;
  bool mHasGlbBin = false;
  std::vector<std::string> mBuffers;          // decoded or read buffers (not GLB's)
  std::vector<std::string_view> mBufferData;  // each buffer's first byteLength bytes
  std::vector<uint64_t> mMeshTriangles;       // per mesh, all its primitives
};

}  // namespace

std::string describeJsonError(std::string_view text, size_t byte, const std::string& what) {
  size_t line = 1, column = 1;
  const size_t upTo = std::min(byte > 0 ? byte - 1 : 0, text.size());
  for (size_t i = 0; i < upTo; ++i) {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  // nlohmann's message repeats the position; keep only the reason after it.
  std::string reason = what;
  const size_t colon = reason.find(": ", std::min(reason.find("column"), reason.size()));
  if (colon != std::string::npos) reason = reason.substr(colon + 2);
  // Cut short: the parser ran out of input, or stopped at the last byte inside a token (an
  // unterminated string); not when the text went on after a complete value.
  const bool truncated =
      reason.find("unexpected end of input") != std::string::npos ||
      (byte >= text.size() && reason.find("expected end of input") == std::string::npos);
  return std::string(truncated ? "truncated JSON" : "invalid JSON") + " at line " +
         std::to_string(line) + ", column " + std::to_string(column) + ": " + reason;
}

void checkGltfFile(const fs::path& path, std::string_view bytes, bool binary) {
  GltfChecker(path, bytes, binary).run();
}

}  // namespace deepimage::detail
