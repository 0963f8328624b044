#pragma once
// Command-line changes to a loaded scene, for render, bench and stats: every material's
// opacity or colour (a bare mesh file renders opaque unless told otherwise), and every view's
// camera (mesh files get a framing view that may not be the one wanted).
#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "deepimage/Scene.h"

namespace deepimage::cli {

struct SceneOverrides {
  std::string opacity, color, eye, target, fov;

  void add(CLI::App& cmd);
  // Parses the options given; throws Error naming the option. Before any work is done.
  void check() const;
  void apply(Scene& scene) const;

 private:
  struct Parsed {
    std::optional<float> opacity, fov;
    std::optional<glm::vec3> color, eye, target;
  };
  Parsed parse() const;
};

}  // namespace deepimage::cli
