#include "scene/loaders/MeshCache.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <system_error>
#include <type_traits>

#include "deepimage/AtomicFile.h"
#include "deepimage/DataPaths.h"
#include "deepimage/Error.h"
#include "deepimage/SceneLoader.h"
#include "scene/loaders/LoaderDetail.h"

namespace deepimage::detail {

namespace fs = std::filesystem;

namespace {

constexpr char kMagic[8] = {'D', 'I', 'M', 'E', 'S', 'H', 'C', '\n'};
constexpr uint32_t kFormatVersion = 2;  // 2: arrays 16-byte aligned
constexpr size_t kHeaderSize = 8 + 4 + 4 + 8 + 8 + 8;

inline uint64_t rotl(uint64_t x, int r) {
  return (x << r) | (x >> (64 - r));
}

inline uint64_t finalMix(uint64_t h) {
  h ^= h >> 33;
  h *= 0xff51afd7ed558ccdULL;
  h ^= h >> 33;
  h *= 0xc4ceb9fe1a85ec53ULL;
  return h ^ (h >> 33);
}

// A damaged entry: caught by the reader, which then loads the file afresh.
struct Corrupt : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Writer {
 public:
  template <class T>
  void put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  void putString(const std::string& s) {
    put(uint64_t(s.size()));
    bytes.append(s);
  }
  // Array data starts 16-byte aligned (from the entry's start), so that the reader can copy it
  // out of the mapped file as T.
  template <class T>
  void putArray(const std::vector<T>& v) {
    put(uint64_t(v.size()));
    bytes.append((16 - (kHeaderSize + bytes.size()) % 16) % 16, '\0');
    bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::string bytes;
};

class Reader {
 public:
  explicit Reader(std::string_view bytes) : mBytes(bytes) {}
  template <class T>
  T get() {
    T value;
    std::memcpy(&value, take(sizeof(T)), sizeof(T));
    return value;
  }
  std::string getString() {
    const uint64_t n = get<uint64_t>();
    const char* p = take(n);
    return std::string(p, n);
  }
  template <class T>
  std::vector<T> getArray() {
    const uint64_t n = get<uint64_t>();
    take((16 - (kHeaderSize + mAt) % 16) % 16);
    if (n > mBytes.size() / sizeof(T)) throw Corrupt("array larger than the entry");
    const T* p = reinterpret_cast<const T*>(take(n * sizeof(T)));
    return std::vector<T>(p, p + n);  // no zero-filling first: these are the big arrays
  }
  uint32_t getCount(size_t minBytesEach) {
    const uint32_t n = get<uint32_t>();
    if (size_t(n) * minBytesEach > mBytes.size() - mAt) throw Corrupt("count beyond the entry");
    return n;
  }
  bool done() const { return mAt == mBytes.size(); }

 private:
  const char* take(uint64_t n) {
    if (n > mBytes.size() - mAt) throw Corrupt("truncated");
    const char* p = mBytes.data() + mAt;
    mAt += n;
    return p;
  }
  std::string_view mBytes;
  size_t mAt = 0;
};

struct Input {
  std::string path;
  uint64_t size = 0;
  uint64_t hash = 0;
};

Input hashInput(const fs::path& path) {
  const std::string bytes = readFileBytes(path);
  return {path.string(), bytes.size(), hashBytes(bytes.data(), bytes.size())};
}

std::string hex(uint64_t v) {
  static const char* kDigits = "0123456789abcdef";
  std::string s(16, '0');
  for (int i = 15; i >= 0; --i, v >>= 4) s[size_t(i)] = kDigits[v & 15];
  return s;
}

void writeScene(Writer& w, const Scene& scene) {
  w.putString(scene.name);
  w.put(uint32_t(scene.meshes.size()));
  for (const Mesh& m : scene.meshes) {
    w.putString(m.name);
    w.putArray(m.positions);
    w.putArray(m.normals);
    w.putArray(m.uvs);
    w.putArray(m.indices);
    w.put(m.material);
  }
  w.put(uint32_t(scene.materials.size()));
  for (const Material& m : scene.materials) {
    w.putString(m.name);
    w.put(m.baseColor);
    w.put(m.opacity);
    w.put(m.diffuseTexture);
  }
  w.put(uint32_t(scene.textures.size()));
  for (const Texture& t : scene.textures) {
    w.putString(t.name());
    w.put(int32_t(t.width()));
    w.put(int32_t(t.height()));
    w.putArray(t.texels());
  }
  w.put(uint32_t(scene.instances.size()));
  for (const Instance& i : scene.instances) {
    w.put(i.mesh);
    w.put(i.transform);
    w.put(uint8_t(i.material.has_value()));
    w.put(i.material.value_or(0));
  }
}

Scene readScene(Reader& r) {
  Scene scene;
  scene.name = r.getString();
  scene.meshes.resize(r.getCount(40));
  for (Mesh& m : scene.meshes) {
    m.name = r.getString();
    m.positions = r.getArray<glm::vec3>();
    m.normals = r.getArray<glm::vec3>();
    m.uvs = r.getArray<glm::vec2>();
    m.indices = r.getArray<uint32_t>();
    m.material = r.get<uint32_t>();
  }
  scene.materials.resize(r.getCount(32));
  for (Material& m : scene.materials) {
    m.name = r.getString();
    m.baseColor = r.get<glm::vec4>();
    m.opacity = r.get<float>();
    m.diffuseTexture = r.get<int32_t>();
  }
  const uint32_t textures = r.getCount(24);
  scene.textures.reserve(textures);
  for (uint32_t t = 0; t < textures; ++t) {
    std::string name = r.getString();
    const int32_t width = r.get<int32_t>();
    const int32_t height = r.get<int32_t>();
    try {
      scene.textures.push_back(
          Texture::fromChain(std::move(name), width, height, r.getArray<uint32_t>()));
    } catch (const Error& e) {
      throw Corrupt(e.what());
    }
  }
  scene.instances.resize(r.getCount(69));
  for (Instance& i : scene.instances) {
    i.mesh = r.get<uint32_t>();
    i.transform = r.get<glm::mat4>();
    const bool hasMaterial = r.get<uint8_t>() != 0;
    const uint32_t material = r.get<uint32_t>();
    if (hasMaterial) i.material = material;
  }
  // What the renderer relies on, checked again: the checksum guards against damage, not
  // against an entry written by a different build that shares the versions by mistake.
  for (const Mesh& m : scene.meshes) {
    const size_t n = m.positions.size();
    if (m.indices.size() % 3 || (!m.normals.empty() && m.normals.size() != n) ||
        (!m.uvs.empty() && m.uvs.size() != n) || m.material >= scene.materials.size())
      throw Corrupt("inconsistent mesh");
    for (uint32_t i : m.indices)
      if (i >= n) throw Corrupt("index out of range");
  }
  for (const Material& m : scene.materials)
    if (m.diffuseTexture < -1 || m.diffuseTexture >= int32_t(scene.textures.size()))
      throw Corrupt("texture index out of range");
  for (const Instance& i : scene.instances)
    if (i.mesh >= scene.meshes.size() || (i.material && *i.material >= scene.materials.size()))
      throw Corrupt("instance out of range");
  scene.views.push_back(scene.framingView());
  return scene;
}

// The entry's scene if it is intact and everything it depends on is unchanged.
std::optional<Scene> readEntry(const fs::path& entry, uint64_t key, const std::string& source,
                               const Input& sourceInput, std::vector<std::string>& warnings) {
  std::error_code ec;
  if (!fs::is_regular_file(entry, ec)) return std::nullopt;
  // Mapped rather than read: no zero-filled buffer and no copy through the kernel.
  const int fd = ::open(entry.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  struct stat st {};
  if (::fstat(fd, &st) != 0 || st.st_size <= 0) {
    ::close(fd);
    return std::nullopt;
  }
  const size_t length = size_t(st.st_size);
  void* map = ::mmap(nullptr, length, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
  ::close(fd);
  if (map == MAP_FAILED) return std::nullopt;
  struct Unmap {
    void* p;
    size_t n;
    ~Unmap() { ::munmap(p, n); }
  } unmap{map, length};
  const std::string_view bytes(static_cast<const char*>(map), length);
  try {
    Reader header(bytes.substr(0, std::min(bytes.size(), kHeaderSize)));
    char magic[8];
    for (char& c : magic) c = header.get<char>();
    if (std::memcmp(magic, kMagic, 8) != 0) throw Corrupt("not a mesh cache entry");
    if (header.get<uint32_t>() != kFormatVersion) throw Corrupt("format version");
    if (header.get<uint32_t>() != kMeshLoaderVersion) throw Corrupt("loader version");
    if (header.get<uint64_t>() != key) throw Corrupt("key");
    const uint64_t size = header.get<uint64_t>();
    const uint64_t checksum = header.get<uint64_t>();
    if (size != bytes.size() - kHeaderSize) throw Corrupt("size");
    const std::string_view payload = bytes.substr(kHeaderSize);
    if (hashBytes(payload.data(), payload.size(), key) != checksum) throw Corrupt("checksum");

    Reader r(payload);
    if (r.getString() != source) return std::nullopt;
    if (r.get<uint64_t>() != sourceInput.size || r.get<uint64_t>() != sourceInput.hash)
      return std::nullopt;
    const uint32_t inputs = r.getCount(24);
    for (uint32_t i = 0; i < inputs; ++i) {
      Input recorded;
      recorded.path = r.getString();
      recorded.size = r.get<uint64_t>();
      recorded.hash = r.get<uint64_t>();
      if (fs::file_size(recorded.path, ec) != recorded.size || ec) return std::nullopt;
      if (hashInput(recorded.path).hash != recorded.hash) return std::nullopt;
    }
    const uint32_t missing = r.getCount(8);
    for (uint32_t i = 0; i < missing; ++i)
      if (fs::exists(r.getString(), ec)) return std::nullopt;
    const uint32_t warningCount = r.getCount(8);
    std::vector<std::string> recordedWarnings;
    for (uint32_t i = 0; i < warningCount; ++i) recordedWarnings.push_back(r.getString());
    Scene scene = readScene(r);
    if (!r.done()) throw Corrupt("trailing bytes");
    warnings = std::move(recordedWarnings);
    return scene;
  } catch (const Corrupt&) {
    return std::nullopt;  // rewritten by the caller
  } catch (const Error&) {
    return std::nullopt;  // an input vanished between the checks: load afresh
  }
}

void writeEntry(const fs::path& entry, uint64_t key, const std::string& source,
                const Input& sourceInput, const MeshLoadRecord& record, const Scene& scene) {
  Writer w;
  // Reserved at once: growing a string of a hundred megabytes by doubling copies it twice over.
  size_t estimate = 1 << 20;
  for (const Mesh& m : scene.meshes)
    estimate += m.positions.size() * 12 + m.normals.size() * 12 + m.uvs.size() * 8 +
                m.indices.size() * 4 + 128;
  for (const Texture& t : scene.textures) estimate += t.texels().size() * 4 + 128;
  w.bytes.reserve(estimate);
  w.putString(source);
  w.put(sourceInput.size);
  w.put(sourceInput.hash);
  std::vector<Input> inputs;
  for (const fs::path& p : record.inputs) inputs.push_back(hashInput(p));
  w.put(uint32_t(inputs.size()));
  for (const Input& in : inputs) {
    w.putString(in.path);
    w.put(in.size);
    w.put(in.hash);
  }
  w.put(uint32_t(record.missing.size()));
  for (const fs::path& p : record.missing) w.putString(p.string());
  w.put(uint32_t(record.warnings.size()));
  for (const std::string& s : record.warnings) w.putString(s);
  writeScene(w, scene);

  Writer header;
  for (char c : kMagic) header.put(c);
  header.put(kFormatVersion);
  header.put(kMeshLoaderVersion);
  header.put(key);
  header.put(uint64_t(w.bytes.size()));
  header.put(hashBytes(w.bytes.data(), w.bytes.size(), key));

  fs::create_directories(entry.parent_path());
  io::writeAtomically(entry, [&](const fs::path& temp) {
    std::ofstream out(temp, std::ios::binary);
    out.write(header.bytes.data(), std::streamsize(header.bytes.size()));
    out.write(w.bytes.data(), std::streamsize(w.bytes.size()));
    out.close();
    if (!out) throw FileError(temp.string(), "cannot write the mesh cache entry");
  });
}

}  // namespace

uint64_t hashBytes(const void* data, size_t size, uint64_t seed) {
  // Four independent lanes of 8-byte words keep the multiplier busy; memcpy reads unaligned.
  constexpr uint64_t kMul = 0x9e3779b97f4a7c15ULL;
  uint64_t lane[4] = {seed ^ 0x243f6a8885a308d3ULL, seed ^ 0x13198a2e03707344ULL,
                      seed ^ 0xa4093822299f31d0ULL, seed ^ 0x082efa98ec4e6c89ULL};
  const auto* p = static_cast<const unsigned char*>(data);
  size_t i = 0;
  for (; i + 32 <= size; i += 32) {
    for (int k = 0; k < 4; ++k) {
      uint64_t w;
      std::memcpy(&w, p + i + 8 * k, 8);
      lane[k] = rotl((lane[k] ^ w) * kMul, 31);
    }
  }
  uint64_t tail[4] = {0, 0, 0, 0};
  std::memcpy(tail, p + i, size - i);
  for (int k = 0; k < 4; ++k) lane[k] = rotl((lane[k] ^ tail[k]) * kMul, 31);
  uint64_t h = uint64_t(size) * kMul;
  for (int k = 0; k < 4; ++k) h = finalMix(h ^ lane[k]) + uint64_t(k);
  return finalMix(h);
}

fs::path meshCacheFolder() {
  return DataPaths::fromEnvironment().cache / "meshes";
}

bool meshCacheEnabled() {
  const char* off = std::getenv("DEEPIMAGE_NO_CACHE");
  return !(off && std::string(off) == "1");
}

Scene loadMeshFileCached(const fs::path& path, const std::function<Scene(MeshLoadRecord&)>& load) {
  MeshLoadRecord record;
  std::error_code ec;
  if (!meshCacheEnabled() || !fs::is_regular_file(path, ec)) return load(record);
  const std::string bytes = readFileBytes(path);
  const std::string source = path.string();
  const Input sourceInput{source, bytes.size(), hashBytes(bytes.data(), bytes.size())};
  const fs::path absolute = fs::absolute(path, ec).lexically_normal();
  uint64_t key = hashBytes(source.data(), source.size(), kMeshLoaderVersion);
  key = hashBytes(absolute.native().data(), absolute.native().size(), key);
  // A load that may read outside the file's folder is another load: its entry must never serve
  // one that may not (which would refuse those files).
  const char outside = allowOutsidePaths() ? 1 : 0;
  key = hashBytes(&outside, 1, key);
  // Named by the path, not the bytes: an edited file replaces its entry instead of leaving the
  // old one behind. The bytes (and the loader version) decide whether the entry is used.
  const fs::path entry = meshCacheFolder() / (hex(key) + ".bin");

  std::vector<std::string> warnings;
  if (std::optional<Scene> cached = readEntry(entry, key, source, sourceInput, warnings)) {
    for (const std::string& w : warnings) std::cerr << w << "\n";
    return std::move(*cached);
  }
  Scene scene = load(record);
  for (std::vector<fs::path>* list : {&record.inputs, &record.missing}) {
    std::sort(list->begin(), list->end());
    list->erase(std::unique(list->begin(), list->end()), list->end());
  }
  if (record.cacheable) {
    try {
      writeEntry(entry, key, source, sourceInput, record, scene);
    } catch (const std::exception& e) {
      // A read-only or full cache folder costs the next load its speed, nothing else.
      std::cerr << "deepimage: warning: mesh cache not written: " << e.what() << "\n";
    }
  }
  return scene;
}

}  // namespace deepimage::detail
