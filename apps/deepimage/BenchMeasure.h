#pragma once
// deepimage bench's measuring side: frames run through the backend seam
// (include/deepimage/Backend.h), timed after warm-up runs, into BenchResults' rows and columns.
// Nothing here formats; BenchFormat.h does.
#include <span>
#include <vector>

#include "BenchResults.h"
#include "deepimage/Backend.h"

namespace deepimage::cli {

// How bench runs frames on a backend. sharedCapture: capture apart, then every technique
// resolves that one capture (the CPU; capture times are the captures' wall times). Otherwise
// each frame is a capture and a resolve (GL: the counts stay on the GPU, as in a real-time
// frame). resolveByStage: Table 3.1 lists each resolve pass (GPU timer queries) rather than
// the resolve's total.
struct BenchPolicy {
  bool sharedCapture = true;
  bool resolveByStage = false;
};
BenchPolicy benchPolicy(BackendKind kind);

// The process's CPU time so far in ms, every thread, user + system (getrusage).
double processCpuMs();

struct Repeats {
  int warmup = 1;
  int repeat = 3;
};

// Names for the rows of one view and layout.
struct RowNames {
  std::string scene, view, layout;
};

// The CPU reference of the view on the CPU backend: its capture's per-pixel counts and the
// REFERENCE resolve. Leaves the capture in `cpu`.
struct Reference {
  Image image;
  std::vector<uint32_t> counts;
};
Reference captureReference(Backend& cpu, const Scene& scene, const View& view,
                           const FrameOptions& options);

// The technique rows of one view and layout on the CPU backend (sharedCapture): captures timed
// apart, then every technique's resolves of that capture, each image against the REFERENCE
// resolve. `counts` receives the capture's per-pixel counts, `reference` its REFERENCE image.
std::vector<BenchRow> measureSharedCapture(Backend& backend, const Scene& scene, const View& view,
                                           const FrameOptions& options,
                                           const std::vector<Technique>& techniques,
                                           const Repeats& repeats, const RowNames& names,
                                           Reference& reference);

// The technique rows of one view and layout on a backend that runs whole frames (GL), in each
// resolve stage given, every frame's image against the CPU reference. Techniques the backend
// cannot run are skipped with a note on stderr.
std::vector<BenchRow> measureFrames(Backend& backend, const Scene& scene, const View& view,
                                    const FrameOptions& options,
                                    const std::vector<Technique>& techniques,
                                    const std::vector<GlResolveStage>& stages,
                                    const Repeats& repeats, const RowNames& names,
                                    const Reference& reference);

// One Table 3.1 column: each timed capture's stages, then one BMA-RBS-L resolve of it.
LfbColumn measureLfbColumn(Backend& backend, const Scene& scene, const View& view,
                           FrameOptions options, const Repeats& repeats, const std::string& label,
                           const RowNames& names);

}  // namespace deepimage::cli
