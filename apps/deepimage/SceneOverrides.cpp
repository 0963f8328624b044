#include "SceneOverrides.h"

#include "CommandSupport.h"

#include <cmath>
#include <sstream>
#include <vector>

#include "deepimage/Error.h"

namespace deepimage::cli {
namespace {

// n comma-separated finite numbers, each in [lo, hi].
std::vector<float> parseNumbers(const std::string& option, const std::string& text, size_t n,
                                float lo, float hi, const std::string& expected) {
  return parseNumberList(text, n, lo, hi, Error(option + " '" + text + "': expected " + expected));
}

glm::vec3 vec3Of(const std::vector<float>& v) {
  return {v[0], v[1], v[2]};
}

}  // namespace

void SceneOverrides::add(CLI::App& cmd) {
  cmd.add_option("--opacity", opacity,
                 "Every material's opacity, 0..1 (a mesh file without material alpha is opaque)");
  cmd.add_option("--color", color, "Every material's base colour R,G,B, sRGB in 0..1");
  cmd.add_option("--eye", eye, "Camera position X,Y,Z for every view");
  cmd.add_option("--target", target, "Camera target X,Y,Z for every view");
  cmd.add_option("--fov", fov, "Vertical field of view in degrees for every view");
}

SceneOverrides::Parsed SceneOverrides::parse() const {
  constexpr float kHuge = 3.0e38f;
  Parsed p;
  if (!opacity.empty())
    p.opacity = parseNumbers("--opacity", opacity, 1, 0.0f, 1.0f, "a number in 0..1")[0];
  if (!color.empty())
    p.color = vec3Of(parseNumbers("--color", color, 3, 0.0f, 1.0f, "three numbers R,G,B in 0..1"));
  if (!eye.empty()) p.eye = vec3Of(parseNumbers("--eye", eye, 3, -kHuge, kHuge, "X,Y,Z"));
  if (!target.empty())
    p.target = vec3Of(parseNumbers("--target", target, 3, -kHuge, kHuge, "X,Y,Z"));
  if (!fov.empty()) p.fov = parseNumbers("--fov", fov, 1, 1.0f, 179.0f, "degrees, 1 to 179")[0];
  if (p.eye && p.target && *p.eye == *p.target)
    throw Error("--eye and --target: the camera's eye must be away from its target");
  return p;
}

void SceneOverrides::check() const {
  parse();
}

void SceneOverrides::apply(Scene& scene) const {
  const Parsed p = parse();
  for (Material& m : scene.materials) {
    if (p.opacity) {
      m.opacity = *p.opacity;
      m.baseColor.a = 1.0f;  // the given opacity is the whole of it
    }
    if (p.color) m.baseColor = glm::vec4(*p.color, m.baseColor.a);
  }
  for (View& v : scene.views) {
    if (p.eye) v.camera.eye = *p.eye;
    if (p.target) v.camera.target = *p.target;
    if (p.fov) v.camera.fovYDegrees = *p.fov;
    if ((p.eye || p.target) && v.camera.eye == v.camera.target)
      throw Error("--eye and --target: view '" + v.name + "' would look from its target");
  }
}

}  // namespace deepimage::cli
