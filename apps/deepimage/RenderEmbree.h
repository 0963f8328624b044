#pragma once
// deepimage render --backend embree: the Embree peer (issue 7) on the command line, with the
// rasterizer's scene, view, shading, culling and compositing options.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "CommandSupport.h"
#include "SceneOverrides.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Technique.h"

namespace deepimage::cli {

struct EmbreeRenderRequest {
  std::string scene;
  std::string view;
  std::optional<Size> size;
  std::string output;
  std::string statsJson;
  std::string deepOut;
  bool deepHalf = false;
  int threads = 0;
  Shading shading = Shading::Lit;
  CullMode cull = CullMode::None;
  CompositeOperator op = CompositeOperator::Over;
  float earlyExit = 0.0f;
  bool quiet = false;
  std::string bvhQuality = "medium";  // low, medium or high
  SceneOverrides overrides;
  bool stats = false;  // also the shading's ns per fragment and the static / dynamic frame
};

// Throws Error naming the first option given on the command line that only the rasterizer's
// LFB pipeline understands (layouts, techniques, MAX_FRAGS): Embree keeps every hit anyway.
void refuseLfbOnlyOptions(const CLI::App& render);

int runRenderEmbree(const EmbreeRenderRequest& request);

}  // namespace deepimage::cli
