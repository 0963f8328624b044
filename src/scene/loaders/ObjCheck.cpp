// Structural check of an OBJ file before assimp reads it. Assimp's OBJ reader is lenient: a file
// cut mid-line ("v 1.0 2." or "f 1 2") loads as a smaller or different mesh, NaN coordinates
// are taken as numbers, and a two-vertex face only fails later in a confusing validation
// message. This pass reads every line once and reports the first problem with its line number.
#include <array>
#include <charconv>
#include <cmath>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

#include "deepimage/Error.h"
#include "scene/loaders/LoaderDetail.h"

namespace deepimage::detail {

namespace fs = std::filesystem;

namespace {

// Every statement of the OBJ specification (geometry, free-form, grouping, display and
// rendering attributes); anything else is a corrupted or truncated line.
constexpr std::array<std::string_view, 39> kKnownStatements = {
    "v",        "vt",    "vn",    "vp",     "f",      "l",          "p",        "o",
    "g",        "s",     "mg",    "usemtl", "mtllib", "cstype",     "deg",      "bmat",
    "step",     "curv",  "curv2", "surf",   "parm",   "trim",       "hole",     "scrv",
    "sp",       "end",   "con",   "bevel",  "lod",    "maplib",     "usemap",   "c_interp",
    "d_interp", "ctech", "stech", "call",   "csh",    "shadow_obj", "trace_obj"};

bool isKnown(std::string_view keyword) {
  for (std::string_view k : kKnownStatements)
    if (k == keyword) return true;
  return false;
}

inline bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

// Splits a line into whitespace-separated tokens without allocating per token.
void tokenize(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && isSpace(line[i])) ++i;
    const size_t start = i;
    while (i < line.size() && !isSpace(line[i])) ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
}

bool parseFloat(std::string_view s, double& value) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size();
}

bool parseInt(std::string_view s, long long& value) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), value);
  return ec == std::errc() && end == s.data() + s.size();
}

struct Counts {
  long long v = 0, vt = 0, vn = 0;
};

// The largest positive index seen per attribute and where: OBJ numbers vertices over the
// whole file, so forward references are checked once the file has been read.
struct MaxRef {
  long long index = 0;
  size_t line = 0;
};

class ObjChecker {
 public:
  explicit ObjChecker(const fs::path& path) : mPath(path) {}

  void checkLine(std::string_view line, size_t lineNo) {
    tokenize(line, mTokens);
    if (mTokens.empty() || mTokens[0][0] == '#') return;
    const std::string_view kw = mTokens[0];
    const size_t args = mTokens.size() - 1;
    if (kw == "v") {
      // x y z, optionally w, or x y z r g b (a common vertex-colour extension).
      if (args != 3 && args != 4 && args != 6 && args != 7)
        fail(lineNo, "vertex with " + std::to_string(args) + " numbers (expected x y z)");
      checkNumbers(lineNo, "vertex");
      ++mCounts.v;
    } else if (kw == "vt") {
      if (args < 1 || args > 3)
        fail(lineNo, "texture coordinate with " + std::to_string(args) + " numbers (expected u v)");
      checkNumbers(lineNo, "texture coordinate");
      ++mCounts.vt;
    } else if (kw == "vn") {
      if (args != 3)
        fail(lineNo, "normal with " + std::to_string(args) + " numbers (expected x y z)");
      checkNumbers(lineNo, "normal");
      ++mCounts.vn;
    } else if (kw == "f") {
      if (args < 3)
        fail(lineNo, "face with " + std::to_string(args) + (args == 1 ? " vertex" : " vertices") +
                         " (need at least 3)");
      for (size_t i = 1; i < mTokens.size(); ++i) checkFaceVertex(lineNo, mTokens[i]);
      ++mFaces;
    } else if (kw == "l" || kw == "p") {
      fail(lineNo, std::string(kw == "l" ? "line" : "point") +
                       " element: only faces with at least 3 vertices can be rendered");
    } else if (kw == "mtllib") {
      checkMtllib(line, lineNo);
    } else if (!isKnown(kw)) {
      fail(lineNo, "unknown statement '" + printable(kw, 40) + "'");
    }
  }

  void finish() {
    if (mFaces == 0)
      throw FileError(mPath.string(), mCounts.v ? "no faces (only " + std::to_string(mCounts.v) +
                                                      " vertices): nothing to render"
                                                : "no vertices and no faces: not an OBJ mesh");
    checkMax(mMaxV, mCounts.v, "vertex");
    checkMax(mMaxVt, mCounts.vt, "texture coordinate");
    checkMax(mMaxVn, mCounts.vn, "normal");
  }

 private:
  [[noreturn]] void fail(size_t lineNo, const std::string& problem) const {
    throw FileError(mPath.string(), "line " + std::to_string(lineNo) + ": " + problem);
  }

  void checkNumbers(size_t lineNo, const char* what) const {
    for (size_t i = 1; i < mTokens.size(); ++i) {
      double value = 0.0;
      if (!parseFloat(mTokens[i], value))
        fail(lineNo, std::string(what) + ": '" + printable(mTokens[i], 40) + "' is not a number");
      if (!std::isfinite(value))
        fail(lineNo,
             std::string(what) + ": '" + printable(mTokens[i], 40) + "' is not a finite number");
    }
  }

  // One face corner: v, v/vt, v//vn or v/vt/vn, 1-based, negative meaning relative to the end.
  void checkFaceVertex(size_t lineNo, std::string_view ref) {
    std::string_view parts[3];
    int n = 0;
    size_t start = 0;
    for (size_t i = 0; i <= ref.size(); ++i) {
      if (i == ref.size() || ref[i] == '/') {
        if (n == 3) fail(lineNo, "malformed face vertex '" + printable(ref, 40) + "'");
        parts[n++] = ref.substr(start, i - start);
        start = i + 1;
      }
    }
    // "v/" and "v/vt/" are cut short; "v//vn" (no texture coordinate) is fine.
    if (parts[0].empty() || (n == 2 && parts[1].empty()) || (n == 3 && parts[2].empty()))
      fail(lineNo, "malformed face vertex '" + printable(ref, 40) + "'");
    checkIndex(lineNo, ref, parts[0], mCounts.v, mMaxV, "vertex");
    if (n >= 2 && !parts[1].empty())
      checkIndex(lineNo, ref, parts[1], mCounts.vt, mMaxVt, "texture coordinate");
    if (n == 3) checkIndex(lineNo, ref, parts[2], mCounts.vn, mMaxVn, "normal");
  }

  void checkIndex(size_t lineNo, std::string_view ref, std::string_view text, long long count,
                  MaxRef& maxRef, const char* what) const {
    long long index = 0;
    if (!parseInt(text, index)) fail(lineNo, "malformed face vertex '" + printable(ref, 40) + "'");
    if (index == 0) fail(lineNo, std::string(what) + " index 0 (OBJ indices start at 1)");
    if (index < 0) {
      if (-index > count)
        fail(lineNo, std::string(what) + " index " + std::to_string(index) + " but only " +
                         std::to_string(count) + " defined so far");
    } else if (index > maxRef.index) {
      maxRef = {index, lineNo};
    }
  }

  void checkMax(const MaxRef& maxRef, long long count, const char* what) const {
    if (maxRef.index > count)
      fail(maxRef.line, std::string(what) + " index " + std::to_string(maxRef.index) +
                            " out of range (the file has " + std::to_string(count) + ")");
  }

  // A missing material library is common in real assets: the mesh still renders with default
  // materials, so warn instead of failing.
  void checkMtllib(std::string_view line, size_t lineNo) const {
    std::string_view rest = line.substr(line.find("mtllib") + 6);
    while (!rest.empty() && isSpace(rest.front())) rest.remove_prefix(1);
    while (!rest.empty() && isSpace(rest.back())) rest.remove_suffix(1);
    if (rest.empty()) fail(lineNo, "mtllib without a file name");
    std::error_code ec;
    const fs::path folder = mPath.parent_path();
    // Assimp reads what is named without asking: it must be a regular file in the OBJ's folder
    // (a FIFO would block it, a directory gives "File read error" without a name).
    const auto usable = [&](std::string_view name) {
      const fs::path file = folder / std::string(name);
      if (!fs::exists(file, ec)) return false;
      try {
        requireRegularFile(file);
      } catch (const FileError& e) {
        fail(lineNo, std::string("mtllib: ") + e.what());
      }
      checkInsideFolder(mPath, file, "material library");
      return true;
    };
    if (usable(rest)) return;
    // Several libraries may be listed on one line.
    bool all = mTokens.size() > 2;
    for (size_t i = 1; i < mTokens.size(); ++i) all = usable(mTokens[i]) && all;
    if (!all)
      std::cerr << "deepimage: warning: " << mPath.string() << ": line " << lineNo
                << ": material library '" << printable(rest)
                << "' not found; using default materials\n";
  }

  fs::path mPath;
  std::vector<std::string_view> mTokens;
  Counts mCounts;
  MaxRef mMaxV, mMaxVt, mMaxVn;
  long long mFaces = 0;
};

}  // namespace

void checkObjFile(const fs::path& path, std::string_view bytes) {
  ObjChecker checker(path);
  std::string joined;  // only used for lines continued with a trailing backslash
  size_t lineNo = 0;
  size_t firstLineOfJoined = 0;
  size_t pos = 0;
  while (pos < bytes.size()) {
    size_t end = bytes.find('\n', pos);
    if (end == std::string_view::npos) end = bytes.size();
    std::string_view line = bytes.substr(pos, end - pos);
    pos = end + 1;
    ++lineNo;
    if (line.find('\0') != std::string_view::npos)
      throw FileError(path.string(),
                      "line " + std::to_string(lineNo) + ": binary data in a text OBJ file");
    std::string_view trimmed = line;
    while (!trimmed.empty() && isSpace(trimmed.back())) trimmed.remove_suffix(1);
    if (!trimmed.empty() && trimmed.back() == '\\') {
      if (joined.empty()) firstLineOfJoined = lineNo;
      joined.append(trimmed.substr(0, trimmed.size() - 1)).push_back(' ');
      continue;
    }
    if (!joined.empty()) {
      joined.append(line);
      checker.checkLine(joined, firstLineOfJoined);
      joined.clear();
    } else {
      checker.checkLine(line, lineNo);
    }
  }
  if (!joined.empty()) checker.checkLine(joined, firstLineOfJoined);
  checker.finish();
}

}  // namespace deepimage::detail
