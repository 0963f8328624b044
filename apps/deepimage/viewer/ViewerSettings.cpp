#include "ViewerSettings.h"

#include <charconv>

#include "deepimage/Error.h"

namespace deepimage::viewer {
namespace {

uint32_t parseCount(const std::string& key, const std::string& value, uint32_t max) {
  uint32_t n = 0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), n);
  if (ec != std::errc() || end != value.data() + value.size() || n > max)
    throw Error("viewer setting '" + key + "': expected a whole number 0 to " +
                std::to_string(max) + ", got '" + value + "'");
  return n;
}

bool parseBool(const std::string& key, const std::string& value) {
  if (value == "true" || value == "on" || value == "1") return true;
  if (value == "false" || value == "off" || value == "0") return false;
  throw Error("viewer setting '" + key + "': expected true or false, got '" + value + "'");
}

const std::string& member(const std::string& key, const std::string& value,
                          const std::vector<std::string>& names) {
  for (const std::string& n : names)
    if (n == value) return n;
  std::string all;
  for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
  throw Error("viewer setting '" + key + "': '" + value + "' is not one of " + all);
}

}  // namespace

const std::vector<std::string>& layoutNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (LfbLayout l : kAllLfbLayouts) v.emplace_back(toString(l));
    return v;
  }();
  return names;
}

const std::vector<std::string>& techniqueNames() {
  static const std::vector<std::string> names = {"BASE-IS", "BASE-IMS", "BASE-RBS-L", "RBS-G",
                                                 "BMA-IS",  "BMA-IMS",  "BMA-RBS-L",  "REFERENCE"};
  return names;
}

const std::vector<std::string>& shadingNames() {
  static const std::vector<std::string> names = {"lit", "unlit", "uv", "normal", "constant"};
  return names;
}

const std::vector<std::string>& compositeNames() {
  static const std::vector<std::string> names = {"over", "under"};
  return names;
}

FrameOptions frameOptions(const ViewerSettings& s, int width, int height) {
  FrameOptions f;
  f.width = width;
  f.height = height;
  f.threads = s.backend == BackendKind::Gl ? 0 : s.threads;
  f.shading = s.shading == "unlit"      ? Shading::Unlit
              : s.shading == "uv"       ? Shading::Uv
              : s.shading == "normal"   ? Shading::Normal
              : s.shading == "constant" ? Shading::Constant
                                        : Shading::Lit;
  f.layout = parseLfbLayout(s.layout);
  f.resolve.technique = parseTechnique(s.technique);
  f.resolve.technique.presort = f.resolve.technique.presort || s.presort;
  f.resolve.op = s.composite == "under" ? CompositeOperator::Under : CompositeOperator::Over;
  f.resolve.maxFrags = s.maxFrags;
  f.resolve.threads = f.threads;
  f.readCounts = true;  // fragments, peak depth complexity and the overlay
  checkBackendOptions(s.backend, f);
  return f;
}

void setSetting(ViewerSettings& s, const std::string& key, const std::string& value) {
  if (key == "backend") {
    const BackendInfo& info = findBackend(value);
    if (!info.usesLfb)
      throw Error("viewer setting 'backend': the viewer runs the LFB backends (cpu, gl), not " +
                  value);
    s.backend = info.kind;
  } else if (key == "lfb") {
    s.layout = member(key, value, layoutNames());
  } else if (key == "technique") {
    parseTechnique(value);  // throws naming the technique
    s.technique = value;
  } else if (key == "presort") {
    s.presort = parseBool(key, value);
  } else if (key == "max_frags") {
    s.maxFrags = parseCount(key, value, 1u << 24);
  } else if (key == "shading") {
    s.shading = member(key, value, shadingNames());
  } else if (key == "composite") {
    s.composite = member(key, value, compositeNames());
  } else if (key == "threads") {
    s.threads = int(parseCount(key, value, 1024));
  } else if (key == "overlay") {
    s.overlay = parseBool(key, value);
  } else if (key == "overlay_scale") {
    s.overlayScale = parseCount(key, value, 1u << 24);
  } else {
    throw Error("unknown viewer setting '" + key +
                "' (backend, lfb, technique, presort, max_frags, shading, composite, threads, "
                "overlay, overlay_scale)");
  }
}

}  // namespace deepimage::viewer
