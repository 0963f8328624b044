#include "CommandSupport.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "deepimage/AtomicFile.h"
#include "deepimage/Backend.h"
#include "deepimage/Error.h"
#include "deepimage/SceneLibrary.h"
#include "deepimage/SceneLoader.h"

namespace deepimage::cli {

namespace fs = std::filesystem;

std::vector<float> parseNumberList(const std::string& text, size_t n, float lo, float hi,
                                   const Error& bad) {
  std::vector<float> values;
  std::istringstream in(text);
  for (std::string part; std::getline(in, part, ',');) {
    size_t used = 0;
    float v = 0.0f;
    try {
      v = std::stof(part, &used);
    } catch (const std::exception&) {
      throw bad;
    }
    if (used != part.size() || !std::isfinite(v) || v < lo || v > hi) throw bad;
    values.push_back(v);
  }
  if (values.size() != n || text.empty() || text.back() == ',') throw bad;
  return values;
}

Size parseSize(const std::string& text) {
  const size_t x = text.find_first_of("xX");
  Size s;
  auto parse = [](std::string_view part, int& out) {
    const auto r = std::from_chars(part.data(), part.data() + part.size(), out);
    return r.ec == std::errc() && r.ptr == part.data() + part.size();
  };
  if (x == std::string::npos || !parse(std::string_view(text).substr(0, x), s.width) ||
      !parse(std::string_view(text).substr(x + 1), s.height))
    throw Error("--size '" + printable(text, 64) +
                "': expected WIDTHxHEIGHT, for example 1920x1080");
  if (s.width < 1 || s.height < 1 || s.width > kMaxImageSide || s.height > kMaxImageSide)
    throw Error("--size '" + printable(text, 64) + "': each side must be between 1 and " +
                std::to_string(kMaxImageSide));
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
  const std::string given = "'" + printable(text, 64) + "'";
  if (used == 0 || scale == 0.0 || !(value > 0.0) || !std::isfinite(value))
    throw Error(given + ": expected a positive size such as 512M or 2G");
  // 0 means "no budget" below: a budget that rounds to nothing, or that no uint64_t holds,
  // must not silently become that.
  const double bytes = value * scale;
  if (bytes < 1.0) throw Error(given + ": less than one byte");
  if (!(bytes <= 0x1p62)) throw Error(given + ": more than 4 EiB");
  return uint64_t(bytes);
}

namespace {

// The output named for the messages: "-o out.png".
std::string describe(const OutputFile& o) {
  return std::string(o.option) + " " + printable(o.path);
}

// The same file whether it exists yet or not: inode identity when both exist (hard links,
// symlinked folders), else the normalized absolute paths.
bool sameFile(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) {
    const bool same = fs::equivalent(a, b, ec);
    if (!ec) return same;
  }
  const fs::path ca = fs::weakly_canonical(fs::absolute(a, ec), ec);
  const fs::path cb = fs::weakly_canonical(fs::absolute(b, ec), ec);
  return ca == cb;
}

}  // namespace

void checkOutputs(const std::vector<OutputFile>& outputs, const std::vector<std::string>& inputs) {
  std::vector<const OutputFile*> given;
  for (const OutputFile& o : outputs) {
    if (o.path.empty()) continue;
    io::checkOutputPath(o.path, o.extension);
    if (io::isPassThroughOutput(o.path)) continue;
    for (const OutputFile* earlier : given)
      if (sameFile(earlier->path, o.path))
        throw Error(describe(*earlier) + " and " + describe(o) +
                    " name the same file: give each output its own path");
    for (const std::string& input : inputs)
      if (!input.empty() && fs::exists(input) && sameFile(input, o.path))
        throw Error(describe(o) + " is also the input " + printable(input) +
                    ": writing it would replace what is read; give another path");
    given.push_back(&o);
  }
}

Scene loadScene(const std::string& nameOrPath, const DataPaths& data) {
  if (isLibraryScene(nameOrPath)) return makeLibraryScene(nameOrPath, data);
  std::error_code ec;
  if (fs::exists(nameOrPath, ec)) {
    // A FIFO or a device would block the read or never end: only regular files are scenes.
    if (!fs::is_regular_file(nameOrPath, ec))
      throw FileError(nameOrPath, fs::is_directory(nameOrPath, ec)
                                      ? "is a directory, not a scene file"
                                      : "not a regular file (a FIFO or a device?)");
    return loadSceneFile(nameOrPath, data);
  }
  std::string names;
  for (const SceneInfo& info : sceneLibrary()) names += (names.empty() ? "" : ", ") + info.name;
  throw Error("--scene '" + printable(nameOrPath) + "': no such scene or file (scenes: " + names +
              "; or give an OBJ, PLY, glTF or JSON scene file)");
}

const View& findView(const Scene& scene, const std::string& name) {
  if (scene.views.empty()) throw Error("scene '" + printable(scene.name) + "' has no views");
  if (name.empty()) return scene.views.front();
  if (const View* v = scene.findView(name)) return *v;
  std::string names;
  for (const View& v : scene.views) names += (names.empty() ? "" : ", ") + v.name;
  throw Error("--view '" + printable(name) + "': scene '" + printable(scene.name) +
              "' has the views " + printable(names, 1024));
}

void addBackendOption(CLI::App& cmd, std::string& backend, std::vector<std::string> only) {
  std::vector<std::string> names;
  std::string help;
  for (const BackendInfo& b : backends()) {
    if (!only.empty() && std::find(only.begin(), only.end(), b.name) == only.end()) continue;
    names.push_back(b.name);
    help += (help.empty() ? "" : "; ") + std::string(b.name) +
            (names.size() == 1 ? " (default): " : ": ") + b.summary +
            (b.available ? "" : " (not in this build)");
  }
  cmd.add_option("--backend", backend, help)->check(CLI::IsMember(names));
}

}  // namespace deepimage::cli
