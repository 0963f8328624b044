#include "BenchMeasure.h"

#include <sys/resource.h>

#include <algorithm>
#include <cstdio>

#include "deepimage/DepthComplexity.h"
#include "deepimage/Error.h"
#include "util/ImageCompare.h"
#include "util/Statistics.h"

namespace deepimage::cli {
namespace {

// The capture's stages a frame pays (transfers apart), into a Table 3.1 column.
void recordCapture(LfbColumn& column, const Frame& frame) {
  for (const FrameStage& s : frame.stages)
    if (s.phase == StagePhase::Capture && !s.transfer)
      column.record(StagePhase::Capture, s.name, s.ms);
}

// A technique row's medians from its timed runs, and the view's depth complexity.
void finishRow(BenchRow& row, const std::vector<double>& captures,
               const std::vector<double>& resolves,
               const std::map<std::string, std::vector<double>>& stageTimes,
               const DepthComplexity& dc) {
  row.captureMs = util::median(captures);
  row.resolveMs = util::median(resolves);
  row.totalMs = row.captureMs + row.resolveMs;
  for (const auto& [stage, v] : stageTimes) row.resolveStages[stage] = util::median(v);
  row.fragments = dc.totalFragments;
  row.peak = dc.peak;
}

}  // namespace

void LfbColumn::record(StagePhase phase, const std::string& name, double ms) {
  for (ColumnStage& s : stages)
    if (s.label == name) {
      s.ms.push_back(ms);
      return;
    }
  stages.push_back({phase, name, {ms}});
}

const ColumnStage* LfbColumn::find(const std::string& name) const {
  for (const ColumnStage& s : stages)
    if (s.label == name) return &s;
  return nullptr;
}

double processCpuMs() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  auto ms = [](const timeval& t) { return double(t.tv_sec) * 1e3 + double(t.tv_usec) * 1e-3; };
  return ms(u.ru_utime) + ms(u.ru_stime);
}

BenchPolicy benchPolicy(BackendKind kind) {
  if (kind == BackendKind::Gl) return {false, true};
  return {true, false};
}

Reference captureReference(Backend& cpu, const Scene& scene, const View& view,
                           const FrameOptions& options) {
  FrameOptions o = options;
  o.readCounts = true;
  o.resolve = ResolveOptions{};
  o.resolve.technique = parseTechnique("REFERENCE");
  Frame frame;
  cpu.capture(scene, view, o, frame);
  cpu.resolve(scene.background, o, frame);
  return {std::move(frame.image), std::move(frame.counts)};
}

std::vector<BenchRow> measureSharedCapture(Backend& backend, const Scene& scene, const View& view,
                                           const FrameOptions& options,
                                           const std::vector<Technique>& techniques,
                                           const Repeats& repeats, const RowNames& names,
                                           Reference& reference) {
  FrameOptions o = options;
  o.readCounts = false;
  Frame frame;  // its image is kept across runs, as a renderer keeps its framebuffer
  std::vector<double> captures, captureCpu;
  auto capture = [&](bool counts) {
    o.readCounts = counts;
    const double cpu = processCpuMs();
    backend.capture(scene, view, o, frame);
    captureCpu.push_back(processCpuMs() - cpu);
    captures.push_back(frame.captureMs);
  };
  for (int i = 0; i < repeats.warmup; ++i) capture(false);
  captures.clear();
  captureCpu.clear();
  for (int i = 0; i < repeats.repeat; ++i) capture(i + 1 == repeats.repeat);
  reference.counts = std::move(frame.counts);
  o.readCounts = false;
  const DepthComplexity dc = summarizeDepthComplexity(reference.counts);
  FrameOptions ref = o;
  ref.resolve = ResolveOptions{};
  ref.resolve.technique = parseTechnique("REFERENCE");
  backend.resolve(scene.background, ref, frame);
  reference.image = frame.image;

  std::vector<BenchRow> rows;
  for (const Technique& t : techniques) {
    const bool inPlace = t.sort == SortKind::RegisterBlockGlobal;
    o.resolve = ResolveOptions{};
    o.resolve.technique = t;
    std::vector<double> resolves, resolveCpu;
    std::map<std::string, std::vector<double>> stageTimes;
    BenchRow row{names.scene, names.view, names.layout, t.name()};
    for (int i = 0; i < repeats.warmup + repeats.repeat; ++i) {
      if (inPlace) capture(false);  // RBS-G sorted the last capture in place
      const double cpu = processCpuMs();
      backend.resolve(scene.background, o, frame);
      resolveCpu.push_back(processCpuMs() - cpu);
      row.exact = row.exact && frame.image.pixels == reference.image.pixels;
      if (i < repeats.warmup) continue;
      resolves.push_back(frame.resolveMs);
      if (i == repeats.warmup) resolveCpu.erase(resolveCpu.begin(), resolveCpu.end() - 1);
      for (const StageTime& s : frame.resolve.stages) stageTimes[s.stage].push_back(s.ms);
      const ResolveStats& rs = frame.resolve;
      row.presortShare =
          rs.sortedPixels ? double(rs.presortedPixels) / double(rs.sortedPixels) : 0.0;
    }
    // RBS-G left the lists sorted: the next technique must see them as captured.
    if (inPlace) backend.capture(scene, view, o, frame);
    finishRow(row, captures, resolves, stageTimes, dc);
    // The timed shared captures' CPU time (RBS-G's own captures are the same capture again).
    const std::vector<double> shared(captureCpu.begin(), captureCpu.begin() + repeats.repeat);
    row.cpuMs = util::median(shared) + util::median(resolveCpu);
    rows.push_back(row);
  }
  return rows;
}

std::vector<BenchRow> measureFrames(Backend& backend, const Scene& scene, const View& view,
                                    const FrameOptions& options,
                                    const std::vector<Technique>& techniques,
                                    const std::vector<GlResolveStage>& stages,
                                    const Repeats& repeats, const RowNames& names,
                                    const Reference& reference) {
  const DepthComplexity dc = summarizeDepthComplexity(reference.counts);
  const std::string label = names.scene + " " + names.view + " " + names.layout;
  std::vector<BenchRow> rows;
  FrameOptions o = options;
  o.readCounts = false;  // a real-time frame: the counts stay on the GPU, summarised there
  for (const Technique& t : techniques)
    for (const GlResolveStage where : stages) {
      o.resolve = ResolveOptions{};
      o.resolve.technique = t;
      o.glResolve = where;
      try {
        backend.check(o);
      } catch (const Error& e) {
        if (where == stages.front())
          std::fprintf(stderr, "note: skipping %s: %s\n", label.c_str(), e.what());
        continue;
      }
      BenchRow row{names.scene, names.view, names.layout, t.name(), toString(where)};
      std::vector<double> captures, resolves;
      std::map<std::string, std::vector<double>> stageTimes;
      Frame frame;
      for (int i = 0; i < repeats.warmup + repeats.repeat; ++i) {
        backend.capture(scene, view, o, frame);
        backend.resolve(scene.background, o, frame);
        // Every frame against the CPU's image: the worst of them is the row's.
        const double identical =
            util::pixelAgreement(reference.image, frame.image, 0.0f).identicalShare();
        row.identical = i == 0 ? identical : std::min(row.identical, identical);
        if (i < repeats.warmup) continue;
        captures.push_back(frame.captureMs);
        resolves.push_back(frame.resolveMs);
        for (const FrameStage& s : frame.stages)
          if (s.phase == StagePhase::Resolve && !s.transfer) stageTimes[s.name].push_back(s.ms);
      }
      finishRow(row, captures, resolves, stageTimes, dc);
      row.exact = row.identical == 1.0;
      rows.push_back(row);
    }
  return rows;
}

LfbColumn measureLfbColumn(Backend& backend, const Scene& scene, const View& view,
                           FrameOptions options, const Repeats& repeats, const std::string& label,
                           const RowNames& names) {
  const BenchPolicy policy = benchPolicy(backend.kind());
  LfbColumn column;
  column.label = label;
  column.scene = names.scene;
  column.view = names.view;
  column.layout = names.layout;
  options.readCounts = false;
  options.resolve = ResolveOptions{};
  options.resolve.technique = parseTechnique("BMA-RBS-L");
  const std::string resolveTotal = "resolve (" + options.resolve.technique.name() + ")";
  Frame frame;
  for (int i = 0; i < repeats.warmup + repeats.repeat; ++i) {
    backend.capture(scene, view, options, frame);
    const size_t captured = frame.stages.size();
    backend.resolve(scene.background, options, frame);
    if (i < repeats.warmup) continue;
    recordCapture(column, frame);
    if (policy.resolveByStage) {
      for (size_t s = captured; s < frame.stages.size(); ++s)
        if (!frame.stages[s].transfer)
          column.record(StagePhase::Resolve, "resolve: " + frame.stages[s].name,
                        frame.stages[s].ms);
    } else {
      column.record(StagePhase::Resolve, resolveTotal, frame.resolveMs);
    }
    column.memory = frame.lfb.memory;
    column.fragments = frame.lfb.fragments;
  }
  return column;
}

}  // namespace deepimage::cli
