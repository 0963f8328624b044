#pragma once
// deepimage render --backend gl: the same frame on the OpenGL backend.
#include <string>

#include "Report.h"
#include "deepimage/GlRenderer.h"

namespace deepimage::cli {

struct GlRenderOutputs {
  std::string image;      // -o
  std::string statsJson;  // --stats-json
  std::string deepOut;    // --deep-out
  bool deepHalf = false;  // --deep-half
  bool memory = false;    // --stats
  bool quiet = false;
};

// Refuses, before any work, what the GL backend cannot do (the message says what to use).
void checkGlRenderOptions(LfbLayout layout, const ResolveOptions& resolve, int threads);

// Renders, writes and prints the same report as the CPU path; `stages` already holds the
// scene load. Returns the exit code.
int renderGl(const Scene& scene, const View& view, const GlRenderOptions& options,
             const GlRenderOutputs& outputs, StageTable& stages);

}  // namespace deepimage::cli
