#pragma once
// deepimage bench's peers: other renderers of exact transparency on the same views, beside
// deepimage's techniques in one run. The Embree peer twice, dynamic (a BVH every frame) and
// static (built once before the timed frames, the build reported apart); with --visibility the
// same views again with constant-colour shading on both sides; with --gl-peer the GL backend on
// Mesa's llvmpipe (software rendering), in a child process bounded by a time limit per view.
#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "BenchMeasure.h"
#include "BenchResults.h"
#include "LfbOptionsCli.h"
#include "Progress.h"
#include "SceneOverrides.h"

namespace deepimage::cli {

// How a peer's frames are run.
enum class PeerRun : uint8_t {
  EveryFrame,   // each timed frame does everything (the dynamic Embree peer builds its BVH)
  BuildOnce,    // one untimed capture builds what the scene needs; the timed frames reuse it
  ChildProcess  // another deepimage process (GL on llvmpipe), killed at the time limit
};

// A peer row of the technique tables. A new peer is a line of peerModes().
struct PeerMode {
  const char* label;  // the row's name: "EMBREE static"
  BackendKind backend;
  PeerRun run;
  const char* description;  // the note above the peers table: what T holds
};
std::span<const PeerMode> peerModes();

// The command line's peer options.
struct PeerOptions {
  bool embree = false;
  bool visibility = false;
  bool glPeer = false;
  double glPeerLimitS = 120.0;

  void add(CLI::App& cmd);
  // Throws Error for options that do not go together (before any work).
  void check(BackendKind measured) const;
};

// What the peers of one view need from the bench run.
struct PeerView {
  const PeerOptions& options;
  bool report = false;  // --out: the Embree peers always
  Backend& cpu;         // the rasterizer, for the constant-shading rows
  std::map<BackendKind, std::unique_ptr<Backend>>& backends;  // the peers', made on first use
  const Scene& scene;
  std::string scenePath;  // as given (the GL peer's child process loads it again)
  const View& view;
  FrameOptions frame;
  const std::vector<Technique>& techniques;
  Repeats repeats;
  RowNames names;
  const Image& reference;  // the CPU's REFERENCE resolve, lit
  const SceneOverrides& overrides;
  const LfbCliOptions& lfb;
  Progress& progress;
};

// The peer rows of a view (after its technique rows, which are in `rows`), and with
// --visibility the rasterizer's and the peers' constant-shading rows; appended to rows.
void measurePeerRows(const PeerView& v, std::vector<BenchRow>& rows);

// The peers against deepimage's fastest exact technique on each view, one table per shading
// ("" for the views' own, "constant"); "" when no peer row is present.
std::string peersTable(const std::vector<BenchRow>& rows, const std::vector<std::string>& columns,
                       const std::function<const BenchRow*(const std::string& label,
                                                           const std::string& column)>& find);

// A view's column in the technique tables: the scene and view, and the layout when not the
// thesis's linearized one.
std::string columnKey(const BenchRow& r);

}  // namespace deepimage::cli
