#pragma once
// What deepimage bench measures (BenchMeasure.h) and then formats (BenchFormat.h): rows of the
// technique tables, columns of the LFB table, histograms and the sort-kernel sweep.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "SortSweep.h"
#include "deepimage/Backend.h"

namespace deepimage::cli {

// One row of Tables 5.2/5.3: a technique (or a peer) on a view and layout, medians in ms.
struct BenchRow {
  std::string scene, view, layout, technique;
  std::string glResolve;  // GL: the resolve stage, fragment or compute
  double captureMs = 0, resolveMs = 0, totalMs = 0;
  // The process's CPU time (every thread, user + system) of capture + resolve, medians; -1 where
  // not measured. On a loaded machine it leaves out the time threads waited for a core.
  double cpuMs = -1;
  std::map<std::string, double> resolveStages;
  uint64_t fragments = 0;
  uint32_t peak = 0;
  double presortShare = 0;
  bool exact = true;  // GL: every frame's image is the CPU reference's, to the bit
  // Peers (EMBREE) cannot be bit-identical: the share of pixels within 2/255 of the reference.
  double agreement = -1.0;
  double identical = -1;  // GL: fraction of pixels bit-identical to the CPU reference
  // "constant": the row of a --visibility run, constant-colour shading; "": the view's own.
  std::string shading;
  // Peers: each stage's median over the timed frames; the static peer's BVH, built once before
  // them (not in T; -1: none); a peer that did not run (skipped) and why, or what it ran.
  std::map<std::string, double> frameStages;
  double buildMs = -1;
  bool skipped = false;
  std::string note;
  bool peer() const { return agreement >= 0.0; }
};

// One stage of a Table 3.1 column: its phase (capture or resolve), its label, every timed run.
struct ColumnStage {
  StagePhase phase = StagePhase::Capture;
  std::string label;
  std::vector<double> ms;
};

// Table 3.1: per-stage capture times and memory of each LFB layout, one column a layout.
struct LfbColumn {
  std::string label;
  std::string scene, view, layout;
  std::vector<ColumnStage> stages;  // in the order the first run met them
  std::vector<MemoryPart> memory;
  uint64_t fragments = 0;

  // Records one run's time of a stage.
  void record(StagePhase phase, const std::string& label, double ms);
  const ColumnStage* find(const std::string& label) const;
};

// Fig 4.6: pixels[n] = pixels holding n fragments, from the first layout's capture.
struct Histogram {
  std::string scene, view;
  std::vector<uint64_t> pixels;
};

// What ran, for the header line and the JSON.
struct BenchSetup {
  int width = 0;
  int height = 0;
  std::string backend;  // "cpu" or "gl"
  std::string device;   // GL: the context's description
  int threads = 0;      // CPU: worker threads
  int warmup = 1;
  int repeat = 3;
};

struct BenchResults {
  std::vector<BenchRow> rows;
  std::vector<LfbColumn> lfbColumns;
  std::vector<Histogram> histograms;
  std::vector<SortSweepPoint> sortSweep;
};

}  // namespace deepimage::cli
