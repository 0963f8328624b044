// Structural check of a PLY file before assimp reads it. Assimp's PLY reader trusts the header:
// an ASCII file cut short silently repeats or drops faces, and a binary file with fewer
// elements than declared trips an ai_assert that aborts the whole process. So this pass walks
// the header and every element the header declares, checking that the data is all there, that
// face lists have at least three corners with in-range indices, and that positions are finite.
#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "deepimage/Error.h"
#include "scene/loaders/LoaderDetail.h"

namespace deepimage::detail {

namespace fs = std::filesystem;

namespace {

enum class Format { Ascii, BinaryLittle, BinaryBig };

enum class Type { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::optional<Type> parseType(std::string_view name) {
  if (name == "char" || name == "int8") return Type::Int8;
  if (name == "uchar" || name == "uint8") return Type::UInt8;
  if (name == "short" || name == "int16") return Type::Int16;
  if (name == "ushort" || name == "uint16") return Type::UInt16;
  if (name == "int" || name == "int32") return Type::Int32;
  if (name == "uint" || name == "uint32") return Type::UInt32;
  if (name == "float" || name == "float32") return Type::Float32;
  if (name == "double" || name == "float64") return Type::Float64;
  return std::nullopt;
}

size_t typeSize(Type t) {
  switch (t) {
    case Type::Int8:
    case Type::UInt8: return 1;
    case Type::Int16:
    case Type::UInt16: return 2;
    case Type::Int32:
    case Type::UInt32:
    case Type::Float32: return 4;
    case Type::Float64: return 8;
  }
  return 0;
}

bool isFloatType(Type t) {
  return t == Type::Float32 || t == Type::Float64;
}

// What the check needs to know about a property besides its layout.
enum class Role { Other, Position, FaceIndices };

struct Property {
  std::string name;
  bool isList = false;
  Type countType = Type::UInt8;
  Type type = Type::Float32;
  Role role = Role::Other;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
};

std::vector<std::string_view> splitWords(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

class PlyChecker {
 public:
  PlyChecker(const fs::path& path, std::string_view bytes) : mPath(path), mBytes(bytes) {}

  void run() {
    parseHeader();
    if (mFormat == Format::Ascii)
      walkAscii();
    else
      walkBinary();
    if (mFirstProblem) fail(*mFirstProblem + shortDataHint());
  }

 private:
  [[noreturn]] void fail(const std::string& problem) const {
    throw FileError(mPath.string(), problem);
  }

  // ---- header ----

  void parseHeader() {
    if (mBytes.substr(0, 3) != "ply" ||
        (mBytes.size() > 3 && mBytes[3] != '\n' && mBytes[3] != '\r'))
      fail("not a PLY file (it does not start with 'ply')");
    if (mBytes.find("end_header") == std::string_view::npos)
      fail("truncated header (no end_header line)");
    size_t pos = 0;
    size_t lineNo = 0;
    bool sawFormat = false;
    bool sawEnd = false;
    while (pos < mBytes.size()) {
      size_t end = mBytes.find('\n', pos);
      if (end == std::string_view::npos) end = mBytes.size();
      const std::string_view line = mBytes.substr(pos, end - pos);
      pos = end + 1;
      ++lineNo;
      if (lineNo == 1) continue;  // "ply"
      const auto words = splitWords(line);
      if (words.empty()) continue;
      const std::string where = "header line " + std::to_string(lineNo) + ": ";
      if (words[0] == "comment" || words[0] == "obj_info") continue;
      if (words[0] == "end_header") {
        sawEnd = true;
        mBodyStart = std::min(pos, mBytes.size());
        mBodyLine = lineNo + 1;
        break;
      }
      if (words[0] == "format") {
        if (words.size() != 3) fail(where + "malformed format line");
        if (words[1] == "ascii")
          mFormat = Format::Ascii;
        else if (words[1] == "binary_little_endian")
          mFormat = Format::BinaryLittle;
        else if (words[1] == "binary_big_endian")
          mFormat = Format::BinaryBig;
        else
          fail(where + "unknown format '" + printable(words[1], 40) + "'");
        sawFormat = true;
      } else if (words[0] == "element") {
        if (words.size() != 3) fail(where + "malformed element line");
        Element e;
        e.name = words[1];
        const auto [p, ec] =
            std::from_chars(words[2].data(), words[2].data() + words[2].size(), e.count);
        if (ec != std::errc() || p != words[2].data() + words[2].size())
          fail(where + "element count '" + printable(words[2], 40) + "' is not a number");
        mElements.push_back(std::move(e));
      } else if (words[0] == "property") {
        if (mElements.empty()) fail(where + "property before any element");
        Property prop;
        if (words.size() >= 2 && words[1] == "list") {
          if (words.size() != 5) fail(where + "malformed list property");
          const auto countType = parseType(words[2]);
          const auto type = parseType(words[3]);
          if (!countType || !type || isFloatType(*countType))
            fail(where + "bad list property types");
          prop.isList = true;
          prop.countType = *countType;
          prop.type = *type;
          prop.name = words[4];
        } else {
          if (words.size() != 3) fail(where + "malformed property line");
          const auto type = parseType(words[1]);
          if (!type) fail(where + "unknown property type '" + printable(words[1], 40) + "'");
          prop.type = *type;
          prop.name = words[2];
        }
        mElements.back().properties.push_back(std::move(prop));
      } else {
        fail(where + "unknown header keyword '" + printable(words[0], 40) + "'");
      }
    }
    if (!sawEnd) fail("truncated header (no end_header line)");
    if (!sawFormat) fail("header has no format line");

    // Roles: vertex positions and face corner lists; the vertex count bounds the indices.
    bool sawVertex = false;
    bool sawFaces = false;
    for (Element& e : mElements) {
      if (e.name == "vertex") {
        sawVertex = true;
        mVertexCount = e.count;
        int axes = 0;
        for (Property& p : e.properties) {
          if (!p.isList && (p.name == "x" || p.name == "y" || p.name == "z")) {
            p.role = Role::Position;
            ++axes;
          }
        }
        if (axes != 3) fail("the vertex element lacks x, y and z properties");
      } else if (e.name == "face") {
        for (Property& p : e.properties) {
          if (p.isList && (p.name == "vertex_indices" || p.name == "vertex_index")) {
            if (isFloatType(p.type)) fail("face vertex indices have a floating-point type");
            p.role = Role::FaceIndices;
            sawFaces = e.count > 0;
          }
        }
      }
    }
    if (!sawVertex) fail("no vertex element");
    if (!sawFaces) fail("no faces (a point cloud?): nothing to render");
  }

  // ---- per-value checks shared by both encodings ----

  // Bad values are noted and the walk goes on: when the data then runs out before the header's
  // counts, the real problem is truncation (a short binary file misread as faces), not the
  // value that happened to look wrong.
  void note(const std::string& problem) {
    if (!mFirstProblem) mFirstProblem = problem;
  }

  void checkPosition(double value, const Element& e, uint64_t i, const Property& p) {
    if (!std::isfinite(value))
      note(e.name + " " + std::to_string(i) + ": " + p.name + " is not a finite number" +
           lineSuffix());
  }

  void checkCornerCount(uint64_t corners, const Element& e, uint64_t i) {
    if (corners < 3)
      note(e.name + " " + std::to_string(i) + " has " + std::to_string(corners) +
           (corners == 1 ? " vertex" : " vertices") + " (need at least 3)" + lineSuffix());
  }

  void checkIndex(long long index, const Element& e, uint64_t i) {
    if (index < 0 || static_cast<uint64_t>(index) >= mVertexCount)
      note(e.name + " " + std::to_string(i) + ": vertex index " + std::to_string(index) +
           " out of range (" + std::to_string(mVertexCount) + " vertices)" + lineSuffix());
  }

  [[noreturn]] void truncated(const Element& e, uint64_t i) const {
    std::string declared;
    for (const Element& d : mElements)
      declared += (declared.empty() ? "" : ", ") + std::to_string(d.count) + " " + d.name;
    fail("truncated: the header declares " + declared + " but the data ends in " + e.name + " " +
         std::to_string(i));
  }

  // A binary file cut short can still parse to its end, misaligned; when the data is smaller
  // than the header allows even with triangles only, say so beside the first bad value.
  std::string shortDataHint() const {
    if (mFormat == Format::Ascii) return "";
    uint64_t minimum = 0;
    for (const Element& e : mElements) {
      uint64_t each = 0;
      for (const Property& p : e.properties)
        each += p.isList ? typeSize(p.countType) +
                               (p.role == Role::FaceIndices ? 3 * typeSize(p.type) : 0)
                         : typeSize(p.type);
      if (each && e.count > (UINT64_MAX - minimum) / each) return "";
      minimum += e.count * each;
    }
    const uint64_t body = mBytes.size() - mBodyStart;
    if (body >= minimum) return "";
    return "; the data is also shorter than the header allows (" + std::to_string(body) +
           " bytes, at least " + std::to_string(minimum) + " expected): truncated?";
  }

  std::string lineSuffix() const {
    return mFormat == Format::Ascii ? " (line " + std::to_string(mLine) + ")" : "";
  }

  // ---- ASCII ----

  // The next whitespace-separated token, counting lines; empty at the end of the file.
  std::string_view nextToken() {
    while (mPos < mBytes.size()) {
      const char c = mBytes[mPos];
      if (c == '\n') {
        ++mLine;
      } else if (c != ' ' && c != '\t' && c != '\r') {
        break;
      }
      ++mPos;
    }
    const size_t start = mPos;
    while (mPos < mBytes.size() && mBytes[mPos] != ' ' && mBytes[mPos] != '\t' &&
           mBytes[mPos] != '\r' && mBytes[mPos] != '\n')
      ++mPos;
    return mBytes.substr(start, mPos - start);
  }

  double asciiNumber(const Element& e, uint64_t i, const Property& p, bool integer) {
    const std::string_view tok = nextToken();
    if (tok.empty()) truncated(e, i);
    std::string_view s = tok;
    if (s[0] == '+') s.remove_prefix(1);
    const char* first = s.data();
    const char* last = s.data() + s.size();
    if (integer) {
      long long value = 0;
      const auto [end, ec] = std::from_chars(first, last, value);
      if (ec == std::errc() && end == last) return static_cast<double>(value);
    } else {
      double value = 0.0;
      const auto [end, ec] = std::from_chars(first, last, value);
      if (ec == std::errc() && end == last) return value;
    }
    fail(e.name + " " + std::to_string(i) + ": property '" + p.name + "': '" + printable(tok, 40) +
         "' is not " + (integer ? "an integer" : "a number") + lineSuffix());
  }

  void walkAscii() {
    mPos = mBodyStart;
    mLine = mBodyLine;
    for (const Element& e : mElements) {
      for (uint64_t i = 0; i < e.count; ++i) {
        for (const Property& p : e.properties) {
          if (!p.isList) {
            const double v = asciiNumber(e, i, p, !isFloatType(p.type));
            if (p.role == Role::Position) checkPosition(v, e, i, p);
            continue;
          }
          const double n = asciiNumber(e, i, p, true);
          if (n < 0)
            note(e.name + " " + std::to_string(i) + ": negative list length" + lineSuffix());
          const auto count = static_cast<uint64_t>(std::max(n, 0.0));
          if (p.role == Role::FaceIndices) checkCornerCount(count, e, i);
          for (uint64_t k = 0; k < count; ++k) {
            const double v = asciiNumber(e, i, p, !isFloatType(p.type));
            if (p.role == Role::FaceIndices) checkIndex(static_cast<long long>(v), e, i);
          }
        }
      }
    }
    const std::string_view extra = nextToken();
    if (!extra.empty())
      fail("data continues after the elements the header declares ('" + printable(extra, 40) +
           "' at line " + std::to_string(mLine) + ")");
  }

  // ---- binary ----

  template <typename T>
  T readRaw(const char* p) const {
    T value;
    std::memcpy(&value, p, sizeof(T));
    const bool fileLittle = mFormat == Format::BinaryLittle;
    const bool hostLittle = std::endian::native == std::endian::little;
    if constexpr (sizeof(T) > 1) {
      if (fileLittle != hostLittle) {
        char b[sizeof(T)];
        std::memcpy(b, &value, sizeof(T));
        for (size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(b[k], b[sizeof(T) - 1 - k]);
        std::memcpy(&value, b, sizeof(T));
      }
    }
    return value;
  }

  double binaryValue(Type t, const Element& e, uint64_t i) {
    const size_t size = typeSize(t);
    if (mBytes.size() - mPos < size) truncated(e, i);
    const char* p = mBytes.data() + mPos;
    mPos += size;
    switch (t) {
      case Type::Int8: return readRaw<int8_t>(p);
      case Type::UInt8: return readRaw<uint8_t>(p);
      case Type::Int16: return readRaw<int16_t>(p);
      case Type::UInt16: return readRaw<uint16_t>(p);
      case Type::Int32: return readRaw<int32_t>(p);
      case Type::UInt32: return readRaw<uint32_t>(p);
      case Type::Float32: return readRaw<float>(p);
      case Type::Float64: return readRaw<double>(p);
    }
    return 0.0;
  }

  void walkBinary() {
    mPos = mBodyStart;
    for (const Element& e : mElements) {
      // Fixed-size elements without checked properties: skip them in one step.
      bool plain = true;
      size_t stride = 0;
      for (const Property& p : e.properties) {
        plain = plain && !p.isList && p.role == Role::Other;
        stride += typeSize(p.type);
      }
      if (plain) {
        const uint64_t available = (mBytes.size() - mPos) / (stride ? stride : 1);
        if (stride && available < e.count) truncated(e, available);
        mPos += static_cast<size_t>(e.count * stride);
        continue;
      }
      for (uint64_t i = 0; i < e.count; ++i) {
        for (const Property& p : e.properties) {
          if (!p.isList) {
            const double v = binaryValue(p.type, e, i);
            if (p.role == Role::Position) checkPosition(v, e, i, p);
            continue;
          }
          const double n = binaryValue(p.countType, e, i);
          if (n < 0) note(e.name + " " + std::to_string(i) + ": negative list length");
          const auto count = static_cast<uint64_t>(std::max(n, 0.0));
          if (p.role == Role::FaceIndices) checkCornerCount(count, e, i);
          if (p.role != Role::FaceIndices) {
            if ((mBytes.size() - mPos) / typeSize(p.type) < count) truncated(e, i);
            mPos += static_cast<size_t>(count * typeSize(p.type));
            continue;
          }
          for (uint64_t k = 0; k < count; ++k)
            checkIndex(static_cast<long long>(binaryValue(p.type, e, i)), e, i);
        }
      }
    }
  }

  fs::path mPath;
  std::string_view mBytes;
  Format mFormat = Format::Ascii;
  std::vector<Element> mElements;
  uint64_t mVertexCount = 0;
  size_t mBodyStart = 0;
  size_t mBodyLine = 0;
  size_t mPos = 0;
  size_t mLine = 0;
  std::optional<std::string> mFirstProblem;
};

}  // namespace

void checkPlyFile(const fs::path& path, std::string_view bytes) {
  PlyChecker(path, bytes).run();
}

}  // namespace deepimage::detail
