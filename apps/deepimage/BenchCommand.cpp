// deepimage bench: the thesis's technique grid (Tables 5.2 and 5.3) measured side by side in
// one run: for each scene view and LFB layout, capture and resolve with every technique,
// after a warm-up, several times; report medians of capture, resolve and total, the speedups
// over BASE-IS, and whether each image equals the reference exactly.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "BenchGl.h"
#include "CommandSupport.h"
#include "Commands.h"
#include "LfbOptionsCli.h"
#include "PlotScript.h"
#include "Progress.h"
#include "Report.h"
#include "SceneOverrides.h"
#include "SortSweep.h"
#include "deepimage/DepthComplexity.h"
#include "deepimage/EmbreeRenderer.h"
#include "deepimage/Error.h"
#include "deepimage/SceneLibrary.h"
#include "deepimage/Technique.h"

namespace deepimage::cli {
namespace {

struct BenchOptions {
  std::vector<std::string> scenes;
  std::vector<std::string> views;
  std::string suite;
  std::string size = "1920x1080";
  std::vector<std::string> techniques;
  std::vector<std::string> layouts{"linearized"};
  int repeat = 3;
  int warmup = 1;
  int threads = 0;
  std::string json;
  std::string markdown;
  LfbCliOptions lfb;
  std::string table = "techniques";
  std::string out;  // report mode: every table, JSON and plots into this folder
  bool embree = false;
  bool quiet = false;
  std::string backend = "cpu";
  std::vector<std::string> glResolve{"fragment"};
  SceneOverrides overrides;
};

// Table 3.1: per-stage capture times and memory of each LFB layout, one column a layout.
struct LfbColumn {
  std::string label;
  std::string scene, view, layout;
  std::vector<std::string> stageOrder;
  std::map<std::string, std::vector<double>> stages;
  std::vector<MemoryPart> memory;
  uint64_t fragments = 0;
  uint32_t rerenders = 0;
};

// Fig 4.6: pixels[n] = pixels holding n fragments, from the first layout's capture.
struct Histogram {
  std::string scene, view;
  std::vector<uint64_t> pixels;
};

struct Row {
  std::string scene, view, layout, technique;
  std::string glResolve;  // GL: the resolve stage, fragment or compute
  double captureMs = 0, resolveMs = 0, totalMs = 0;
  std::map<std::string, double> resolveStages;
  uint64_t fragments = 0;
  uint32_t peak = 0;
  double presortShare = 0;
  bool exact = true;  // GL: every frame's image is the CPU reference's, to the bit
  // Peers (EMBREE) cannot be bit-identical: the share of pixels within 2/255 of the reference.
  double agreement = -1.0;
  double identical = -1;  // GL: fraction of pixels bit-identical to the CPU reference
};

// Share of pixels whose every channel is within 2/255 of the reference's.
double agreementWithin2(const Image& a, const Image& b) {
  if (a.pixels.size() != b.pixels.size() || a.pixels.empty()) return 0.0;
  size_t agree = 0;
  for (size_t p = 0; p < a.pixels.size(); ++p) {
    const glm::vec4 d = glm::abs(a.pixels[p] - b.pixels[p]);
    agree += std::max(std::max(d.r, d.g), std::max(d.b, d.a)) <= 2.0f / 255.0f + 1e-6f;
  }
  return double(agree) / double(a.pixels.size());
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n == 0 ? 0.0 : n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The views of Table 5.2, in its column order.
std::vector<std::pair<std::string, std::string>> thesisSuite() {
  return {{"powerplant", "v1"}, {"powerplant", "v2"}, {"powerplant", "v3"},
          {"atrium", "v1"},     {"atrium", "v2"},     {"hairball", "fwd"},
          {"hairball", "rev"},  {"planes", "fwd"},    {"planes", "rev"}};
}

// A row's (or an LFB column's) name in the tables: the technique (or view), and where the GL
// resolve ran when not in the thesis's fragment pass.
std::string rowLabel(const std::string& name, const std::string& glResolve) {
  return glResolve == "compute" ? name + " (compute)" : name;
}
std::string rowLabel(const Row& r) {
  return rowLabel(r.technique, r.glResolve);
}

std::string markdownTables(const std::vector<Row>& rows) {
  std::vector<std::string> columns, techniques;
  for (const Row& r : rows) {
    const std::string c = r.scene + " " + r.view + (r.layout != "linearized" ? " " + r.layout : "");
    if (std::find(columns.begin(), columns.end(), c) == columns.end()) columns.push_back(c);
    if (std::find(techniques.begin(), techniques.end(), rowLabel(r)) == techniques.end())
      techniques.push_back(rowLabel(r));
  }
  auto find = [&](const std::string& t, const std::string& c) -> const Row* {
    for (const Row& r : rows)
      if (rowLabel(r) == t &&
          r.scene + " " + r.view + (r.layout != "linearized" ? " " + r.layout : "") == c)
        return &r;
    return nullptr;
  };
  std::ostringstream md;
  char buf[64];
  md << "Times in ms (medians), T = total (capture + resolve), R = resolve\n\n| technique |";
  for (const auto& c : columns) md << " " << c << " T | " << c << " R |";
  md << "\n| --- |";
  for (size_t i = 0; i < columns.size(); ++i) md << " ---: | ---: |";
  md << "\n";
  for (const auto& t : techniques) {
    md << "| " << t << " |";
    for (const auto& c : columns) {
      const Row* r = find(t, c);
      if (!r) {
        md << " - | - |";
        continue;
      }
      std::snprintf(buf, sizeof buf, " %.1f | %.1f |", r->totalMs, r->resolveMs);
      md << buf << (r->exact ? "" : " (NOT EXACT)");
    }
    md << "\n";
  }
  if (std::find(techniques.begin(), techniques.end(), "EMBREE") != techniques.end()) {
    md << "\nEMBREE: the Embree peer, every hit of one ray per pixel; T = BVH build + trace + "
          "shade + sort + composite, R = sort + composite\n\nPeers: deepimage's fastest "
          "technique against the Embree peer\n\n| view | fastest technique | T | EMBREE T | "
          "EMBREE / fastest | EMBREE pixels within 2/255 |\n| --- | --- | ---: | ---: | ---: | "
          "---: |\n";
    for (const auto& c : columns) {
      const Row* e = find("EMBREE", c);
      const Row* best = nullptr;
      for (const Row& r : rows)
        if (r.agreement < 0.0 && r.exact &&
            r.scene + " " + r.view + (r.layout != "linearized" ? " " + r.layout : "") == c &&
            (!best || r.totalMs < best->totalMs))
          best = &r;
      if (!e || !best) continue;
      std::snprintf(buf, sizeof buf, " %.1f | %.1f | %.2fx | %.2f%% |\n", best->totalMs, e->totalMs,
                    e->totalMs / best->totalMs, 100.0 * e->agreement);
      md << "| " << c << " | " << rowLabel(*best) << " |" << buf;
    }
  }
  if (std::none_of(rows.begin(), rows.end(), [](const Row& r) { return r.technique == "BASE-IS"; }))
    return md.str();
  md << "\nSpeedup over BASE-IS (Table 5.3 style), T / R\n\n| technique |";
  for (const auto& c : columns) md << " " << c << " |";
  md << " mean T | mean R |\n| --- |";
  for (size_t i = 0; i < columns.size() + 2; ++i) md << " ---: |";
  md << "\n";
  for (const auto& t : techniques) {
    md << "| " << t << " |";
    double sumT = 0, sumR = 0;
    int n = 0;
    for (const auto& c : columns) {
      const Row* r = find(t, c);
      // Against BASE-IS in the same GL resolve stage.
      const Row* b = r ? find(rowLabel("BASE-IS", r->glResolve), c) : nullptr;
      if (!r || !b) {
        md << " - |";
        continue;
      }
      const double st = b->totalMs / r->totalMs, sr = b->resolveMs / r->resolveMs;
      sumT += st, sumR += sr, ++n;
      std::snprintf(buf, sizeof buf, " %.2f / %.2f |", st, sr);
      md << buf;
    }
    std::snprintf(buf, sizeof buf, " %.2f | %.2f |\n", n ? sumT / n : 0.0, n ? sumR / n : 0.0);
    md << buf;
  }
  return md.str();
}

std::string lfbTable(const std::vector<LfbColumn>& columns) {
  std::vector<std::string> stages, parts;
  for (const LfbColumn& c : columns) {
    for (const std::string& s : c.stageOrder)
      if (std::find(stages.begin(), stages.end(), s) == stages.end()) stages.push_back(s);
  }
  // The order of the algorithm, whichever layout came first.
  static const std::vector<std::string> kOrder = {"short-allocation renders",
                                                  "zero tables",
                                                  "allocate tables",
                                                  "geometry",
                                                  "count render",
                                                  "prefix sums",
                                                  "block max + prefix scan",
                                                  "allocate",
                                                  "main render",
                                                  "count summary",
                                                  "resolve (BMA-RBS-L)",
                                                  "resolve: count summary",
                                                  "resolve: presort offsets",
                                                  "resolve: presort templates",
                                                  "resolve: stencil masks",
                                                  "resolve: interval lists",
                                                  "resolve: sort + composite"};
  auto rank = [](const std::string& s) {
    const auto it = std::find(kOrder.begin(), kOrder.end(), s);
    return it == kOrder.end() ? kOrder.size() : size_t(it - kOrder.begin());
  };
  std::stable_sort(stages.begin(), stages.end(),
                   [&](const std::string& a, const std::string& b) { return rank(a) < rank(b); });
  for (const LfbColumn& c : columns) {
    for (const MemoryPart& m : c.memory)
      if (std::find(parts.begin(), parts.end(), m.part) == parts.end()) parts.push_back(m.part);
  }
  std::ostringstream md;
  char buf[64];
  md << "LFB stages in ms (medians; capture, then one resolve) and memory in MiB (Table 3.1 "
        "style)\n\n| stage |";
  for (const LfbColumn& c : columns) md << " " << c.label << " |";
  md << "\n| --- |";
  for (size_t i = 0; i < columns.size(); ++i) md << " ---: |";
  md << "\n";
  auto row = [&](const std::string& name, auto value) {
    md << "| " << name << " |";
    for (const LfbColumn& c : columns) md << " " << value(c) << " |";
    md << "\n";
  };
  for (const std::string& s : stages)
    row(s, [&](const LfbColumn& c) -> std::string {
      const auto it = c.stages.find(s);
      if (it == c.stages.end()) return "-";
      std::snprintf(buf, sizeof buf, "%.2f", median(it->second));
      return buf;
    });
  row("**total**", [&](const LfbColumn& c) {
    double t = 0;
    for (const auto& [name, v] : c.stages) t += median(v);
    std::snprintf(buf, sizeof buf, "**%.1f**", t);
    return std::string(buf);
  });
  for (const std::string& p : parts)
    row("memory: " + p, [&](const LfbColumn& c) -> std::string {
      for (const MemoryPart& m : c.memory)
        if (m.part == p) {
          std::snprintf(buf, sizeof buf, "%.1f", double(m.bytes) / double(1 << 20));
          return buf;
        }
      return "-";
    });
  row("**memory total**", [&](const LfbColumn& c) {
    uint64_t t = 0;
    for (const MemoryPart& m : c.memory) t += m.bytes;
    std::snprintf(buf, sizeof buf, "**%.1f**", double(t) / double(1 << 20));
    return std::string(buf);
  });
  row("fragments", [&](const LfbColumn& c) { return withCommas(c.fragments); });
  return md.str();
}

std::string sortSweepTable(const std::vector<SortSweepPoint>& points) {
  std::vector<std::string> kernels;
  std::vector<int> sizes;
  for (const SortSweepPoint& p : points) {
    if (std::find(kernels.begin(), kernels.end(), p.kernel) == kernels.end())
      kernels.push_back(p.kernel);
    if (std::find(sizes.begin(), sizes.end(), p.n) == sizes.end()) sizes.push_back(p.n);
  }
  std::ostringstream md;
  char buf[64];
  md << "Sort kernels against depth complexity (Fig 3.12): ns per list of n random fragment "
        "keys (medians)\n\n| kernel |";
  for (int n : sizes) md << " " << n << " |";
  md << "\n| --- |";
  for (size_t i = 0; i < sizes.size(); ++i) md << " ---: |";
  md << "\n";
  for (const std::string& k : kernels) {
    md << "| " << k << " |";
    for (int n : sizes)
      for (const SortSweepPoint& p : points)
        if (p.kernel == k && p.n == n) {
          std::snprintf(buf, sizeof buf, " %.0f |", p.nsPerList);
          md << buf;
        }
    md << "\n";
  }
  return md.str();
}

std::string reportHeader(const BenchOptions& o, Size size) {
  std::ostringstream md;
  md << "# deepimage bench report\n\n"
     << size.width << "x" << size.height << ", " << threadCount(o.threads) << " threads, "
     << o.warmup << " warm-up + " << o.repeat << " timed runs per measurement; medians.\n\n";
  return md.str();
}

std::string figureLinks() {
  return "\n![techniques](techniques.png)\n\n![LFB time against fragments](lfb-time-vs-"
         "fragments.png)\n\n![sort kernels](sort-kernels.png)\n\n![depth-complexity "
         "histograms](depth-histograms.png)\n";
}

// One Table 3.1 column: each timed capture records its own stages, then one BMA-RBS-L resolve
// reads the layout back (the other half of the table).
LfbColumn measureLfbColumn(Lfb& lfb, const Scene& scene, const View& view,
                           const RasterOptions& raster, const BenchOptions& o) {
  LfbColumn column;
  column.scene = scene.name;
  column.view = view.name;
  column.layout = toString(lfb.layout());
  column.label = column.scene + " " + column.view + " " + column.layout;
  Image resolveImage;
  for (int i = 0; i < o.warmup + o.repeat; ++i) {
    const LfbStats st = captureLfb(lfb, scene, view, raster);
    ResolveOptions ro;
    ro.technique = parseTechnique("BMA-RBS-L");
    ro.threads = o.threads;
    ResolveStats rs;
    resolveLfb(lfb, scene.background, ro, resolveImage, &rs);
    if (i < o.warmup) continue;
    for (const StageTime& stage : st.stages) {
      if (!column.stages.count(stage.stage)) column.stageOrder.push_back(stage.stage);
      column.stages[stage.stage].push_back(stage.ms);
    }
    column.memory = st.memory;
    column.fragments = st.fragments;
    const std::string name = "resolve (BMA-RBS-L)";
    if (!column.stages.count(name)) column.stageOrder.push_back(name);
    column.stages[name].push_back(rs.totalMs());
  }
  return column;
}

int runBench(const BenchOptions& o) {
  const Size size = parseSize(o.size);
  o.overrides.check();
  if (o.repeat < 1 || o.warmup < 0) throw Error("--repeat must be >= 1 and --warmup >= 0");
  std::vector<std::pair<std::string, std::string>> views;
  if (!o.suite.empty()) {
    if (o.suite != "thesis") throw Error("--suite '" + o.suite + "': the only suite is 'thesis'");
    views = thesisSuite();
  } else {
    if (o.scenes.empty()) throw Error("give --scene (with --view) or --suite thesis");
    for (const std::string& s : o.scenes) {
      if (o.views.empty()) views.push_back({s, ""});
      for (const std::string& v : o.views) views.push_back({s, v});
    }
  }
  const bool report = !o.out.empty();
  if (report) {
    if (o.table != "techniques") throw Error("--out writes every table: leave out --table");
    if (!o.json.empty() || !o.markdown.empty())
      throw Error("--out writes bench.json and bench.md itself: leave out --json and --markdown");
    std::error_code ec;
    std::filesystem::create_directories(o.out, ec);
    if (ec || !std::filesystem::is_directory(o.out))
      throw FileError(o.out, "cannot create the report folder");
  }
  std::vector<Technique> techniques;
  if (o.techniques.empty()) techniques = allTechniques(false);
  if (o.techniques.empty() && report)
    for (const Technique& t : peerTechniques()) techniques.push_back(t);
  for (const std::string& t : o.techniques) techniques.push_back(parseTechnique(t));
  std::vector<LfbLayout> layouts;
  for (const std::string& l : o.layouts) {
    if (l == "all")
      layouts.insert(layouts.end(), std::begin(kAllLfbLayouts), std::end(kAllLfbLayouts));
    else
      layouts.push_back(parseLfbLayout(l));
  }
  if (report)
    checkOutputs({{"--out", (std::filesystem::path(o.out) / "bench.json").string(), ".json"},
                  {"--out", (std::filesystem::path(o.out) / "bench.md").string(), ".md"}});
  else
    checkOutputs({{"--json", o.json, ".json"}, {"--markdown", o.markdown, ".md"}});

  if (o.table != "techniques" && o.table != "lfb")
    throw Error("--table '" + o.table + "': techniques or lfb");
  std::unique_ptr<GlRenderer> gl;
  if (o.backend == "gl") {
    if (o.threads) throw Error("--threads has no meaning with --backend gl");
    if (report || o.embree)
      throw Error(
          "--out and --embree report the CPU backend beside its peers; with --backend "
          "gl use --json and --markdown");
    gl = std::make_unique<GlRenderer>();
  }
  std::vector<GlResolveStage> glStages;
  for (const std::string& name : o.glResolve) {
    const GlResolveStage stage = parseGlResolveStage(name);
    if (std::find(glStages.begin(), glStages.end(), stage) == glStages.end())
      glStages.push_back(stage);
  }
  Progress progress(!o.quiet);
  const DataPaths data = DataPaths::fromEnvironment();
  std::vector<Row> rows;
  std::vector<LfbColumn> lfbColumns;
  std::vector<Histogram> histograms;
  std::map<std::string, Scene> scenes;
  // The rasterizer keeps its buffers across every frame of the run, as a renderer would.
  const std::shared_ptr<RasterWorkspace> workspace = makeRasterWorkspace();
  for (const auto& [scenePath, viewName] : views) {
    progress.stage("loading " + scenePath);
    if (!scenes.count(scenePath)) {
      Scene loaded = loadScene(scenePath, data);
      o.overrides.apply(loaded);
      scenes.emplace(scenePath, std::move(loaded));
    }
    const Scene& scene = scenes.at(scenePath);
    // Tables name a scene file by its stem, as they name a library scene.
    const std::string sceneName = isLibraryScene(scenePath)
                                      ? scenePath
                                      : std::filesystem::path(scenePath).stem().string();
    const View& view = findView(scene, viewName);
    RasterOptions raster;
    raster.width = size.width;
    raster.height = size.height;
    raster.threads = o.threads;
    raster.workspace = workspace;
    for (LfbLayout layout : layouts) {
      const std::string label = sceneName + " " + view.name + " " + toString(layout);
      LfbOptions lo = o.lfb.options();
      const auto lfb = makeLfb(layout, lo);
      if (gl) {
        // The CPU's reference image, once per view and layout, checks every GL frame.
        progress.stage("CPU reference for " + label);
        captureLfb(*lfb, scene, view, raster);
        const DepthComplexity dc = lfbDepthComplexity(*lfb);
        ResolveOptions ref;
        ref.technique = parseTechnique("REFERENCE");
        const Image expected = resolveLfb(*lfb, scene.background, ref);
        GlRenderOptions go;
        go.width = size.width;
        go.height = size.height;
        go.layout = layout;
        go.lfb = lo;
        if (o.table == "lfb") {
          go.resolve.technique = parseTechnique("BMA-RBS-L");
          for (const GlResolveStage where : glStages) {
            const std::string columnLabel = rowLabel(label, toString(where));
            progress.stage("GL " + columnLabel);
            go.resolveStage = where;
            const GlBenchResult g = benchGl(*gl, scene, view, go, o.warmup, o.repeat, expected);
            LfbColumn column;
            column.label = columnLabel;
            column.stageOrder = g.stageOrder;
            column.stages = g.stages;
            column.memory = g.memory;
            column.fragments = g.fragments;
            lfbColumns.push_back(column);
          }
          continue;
        }
        for (const Technique& t : techniques)
          for (const GlResolveStage where : glStages) {
            go.resolve = ResolveOptions{};
            go.resolve.technique = t;
            go.resolveStage = where;
            try {
              checkGlSupport(layout, go.resolve);
            } catch (const Error& e) {
              if (where == glStages.front())
                std::fprintf(stderr, "note: skipping %s: %s\n", label.c_str(), e.what());
              continue;
            }
            progress.stage("GL " + label + " " + t.name() + " (" + toString(where) + ")");
            const GlBenchResult g = benchGl(*gl, scene, view, go, o.warmup, o.repeat, expected);
            Row row{sceneName, view.name, toString(layout), t.name(), toString(where)};
            row.captureMs = median(g.captureMs);
            row.resolveMs = median(g.resolveMs);
            row.totalMs = row.captureMs + row.resolveMs;
            for (const auto& [stage, v] : g.stages)
              if (stage.rfind("resolve: ", 0) == 0) row.resolveStages[stage.substr(9)] = median(v);
            row.fragments = dc.totalFragments;
            row.peak = dc.peak;
            row.exact = g.identicalFraction == 1.0;
            row.identical = g.identicalFraction;
            rows.push_back(row);
          }
        continue;
      }
      std::vector<double> captures;
      auto capture = [&] {
        const auto t = std::chrono::steady_clock::now();
        captureLfb(*lfb, scene, view, raster);
        captures.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t)
                .count());
      };
      progress.stage("capturing " + label);
      if (o.table == "lfb") {
        lfbColumns.push_back(measureLfbColumn(*lfb, scene, view, raster, o));
        continue;
      }
      for (int i = 0; i < o.warmup; ++i) capture();
      captures.clear();
      for (int i = 0; i < o.repeat; ++i) capture();
      const std::vector<uint32_t> counts = pixelCounts(*lfb);
      const DepthComplexity dc = summarizeDepthComplexity(counts);
      if (report && layout == layouts.front())
        histograms.push_back({sceneName, view.name, depthHistogram(counts)});
      ResolveOptions ref;
      ref.technique = parseTechnique("REFERENCE");
      ref.threads = o.threads;
      const Image expected = resolveLfb(*lfb, scene.background, ref);
      for (const Technique& t : techniques) {
        const bool inPlace = t.sort == SortKind::RegisterBlockGlobal;
        progress.stage(label + " " + t.name());
        ResolveOptions ro;
        ro.technique = t;
        ro.threads = o.threads;
        std::vector<double> resolves;
        std::map<std::string, std::vector<double>> stageTimes;
        Image image;  // kept across runs, as a renderer keeps its framebuffer
        Row row{sceneName, view.name, toString(layout), t.name()};
        for (int i = 0; i < o.warmup + o.repeat; ++i) {
          if (inPlace) capture();  // RBS-G sorted the last capture in place
          ResolveStats rs;
          resolveLfb(*lfb, scene.background, ro, image, &rs);
          row.exact = row.exact && image.pixels == expected.pixels;
          if (i < o.warmup) continue;
          resolves.push_back(rs.totalMs());
          for (const StageTime& s : rs.stages) stageTimes[s.stage].push_back(s.ms);
          row.presortShare =
              rs.sortedPixels ? double(rs.presortedPixels) / double(rs.sortedPixels) : 0.0;
        }
        // RBS-G left the lists sorted: the next technique must see them as captured.
        if (inPlace) captureLfb(*lfb, scene, view, raster);
        row.captureMs = median(captures);
        row.resolveMs = median(resolves);
        row.totalMs = row.captureMs + row.resolveMs;
        for (auto& [stage, v] : stageTimes) row.resolveStages[stage] = median(v);
        row.fragments = dc.totalFragments;
        row.peak = dc.peak;
        rows.push_back(row);
      }
      if ((o.embree || report) && layout == layouts.front()) {
        // The peer row, in the first layout's column: a fresh BVH every run, as a renderer of
        // a changing scene would build one every frame.
        progress.stage(sceneName + " " + view.name + " EMBREE");
        EmbreeOptions eo;
        eo.width = size.width;
        eo.height = size.height;
        eo.threads = o.threads;
        std::vector<double> totals, resolves;
        EmbreeResult last;
        for (int i = 0; i < o.warmup + o.repeat; ++i) {
          last = renderEmbree(scene, view, eo);
          if (i < o.warmup) continue;
          const EmbreeStats& es = last.stats;
          totals.push_back(es.buildMs + es.renderMs);
          resolves.push_back(es.sortMs + es.compositeMs);
        }
        Row row{sceneName, view.name, toString(layout), "EMBREE"};
        row.totalMs = median(totals);
        row.resolveMs = median(resolves);
        row.captureMs = row.totalMs - row.resolveMs;
        row.fragments = last.stats.totalHits;
        row.peak = last.stats.maxHitsPerPixel;
        row.agreement = agreementWithin2(last.image, expected);
        rows.push_back(row);
      }
    }
    if (report) {
      // Fig 3.11: every layout on this view, capture stages and one resolve.
      for (LfbLayout layout : kAllLfbLayouts) {
        progress.stage("capturing " + sceneName + " " + view.name + " " + toString(layout));
        const auto lfb = makeLfb(layout, o.lfb.options());
        lfbColumns.push_back(measureLfbColumn(*lfb, scene, view, raster, o));
      }
    }
  }
  std::vector<SortSweepPoint> sortSweep;
  if (report) {
    progress.stage("sort kernels against depth complexity");
    sortSweep = measureSortKernels(std::max(3, o.repeat));
  }
  progress.done();

  std::string md = o.table == "lfb" ? lfbTable(lfbColumns) : markdownTables(rows);
  if (report) md += "\n" + lfbTable(lfbColumns) + "\n" + sortSweepTable(sortSweep);
  if (gl)
    std::printf("deepimage bench: %dx%d, GL backend (%s), %d warm-up + %d timed runs each\n\n%s",
                size.width, size.height, gl->description().c_str(), o.warmup, o.repeat, md.c_str());
  else
    std::printf("deepimage bench: %dx%d, %d threads, %d warm-up + %d timed runs each\n\n%s",
                size.width, size.height, threadCount(o.threads), o.warmup, o.repeat, md.c_str());
  const std::string jsonPath =
      report ? (std::filesystem::path(o.out) / "bench.json").string() : o.json;
  const std::string mdPath =
      report ? (std::filesystem::path(o.out) / "bench.md").string() : o.markdown;
  if (!mdPath.empty())
    writeTextFile(mdPath, report ? reportHeader(o, size) + md + figureLinks() : md);
  if (!jsonPath.empty()) {
    nlohmann::json j;
    j["width"] = size.width;
    j["height"] = size.height;
    j["backend"] = o.backend;
    if (gl)
      j["device"] = gl->description();
    else
      j["threads"] = threadCount(o.threads);
    j["repeat"] = o.repeat;
    j["warmup"] = o.warmup;
    for (const Row& r : rows) {
      nlohmann::json jr{{"scene", r.scene},
                        {"view", r.view},
                        {"lfb", r.layout},
                        {"technique", r.technique},
                        {"capture_ms", r.captureMs},
                        {"resolve_ms", r.resolveMs},
                        {"total_ms", r.totalMs},
                        {"fragments", r.fragments},
                        {"peak", r.peak},
                        {"exact", r.exact},
                        {"presort_share", r.presortShare}};
      if (r.agreement >= 0.0) {
        jr.erase("exact");
        jr["agreement_within_2_255"] = r.agreement;
      }
      for (const auto& [stage, ms] : r.resolveStages) jr["resolve_stages_ms"][stage] = ms;
      if (r.identical >= 0) jr["identical_to_cpu"] = r.identical;
      if (!r.glResolve.empty()) jr["gl_resolve"] = r.glResolve;
      j["rows"].push_back(jr);
    }
    for (const LfbColumn& c : lfbColumns) {
      nlohmann::json jc{{"label", c.label},
                        {"scene", c.scene},
                        {"view", c.view},
                        {"lfb", c.layout},
                        {"fragments", c.fragments}};
      for (const std::string& stage : c.stageOrder)
        jc["stages_ms"][stage] = median(c.stages.at(stage));
      for (const MemoryPart& m : c.memory) jc["memory_bytes"][m.part] = m.bytes;
      j["lfb_columns"].push_back(jc);
    }
    for (const LfbColumn& c : lfbColumns) {
      // Fig 3.11's points: capture is every stage but the resolve.
      double capture = 0, resolve = 0;
      for (const auto& [name, v] : c.stages)
        (name.rfind("resolve", 0) == 0 ? resolve : capture) += median(v);
      j["lfb_points"].push_back({{"scene", c.scene},
                                 {"view", c.view},
                                 {"lfb", c.layout},
                                 {"fragments", c.fragments},
                                 {"capture_ms", capture},
                                 {"resolve_ms", resolve}});
    }
    for (const Histogram& h : histograms)
      j["histograms"].push_back({{"scene", h.scene}, {"view", h.view}, {"pixels", h.pixels}});
    for (const SortSweepPoint& p : sortSweep)
      j["sort_sweep"].push_back({{"kernel", p.kernel}, {"n", p.n}, {"ns_per_list", p.nsPerList}});
    writeTextFile(jsonPath, j.dump(2) + "\n");
    std::printf("\nwrote %s\n", jsonPath.c_str());
  }
  if (report) {
    std::printf("wrote %s\n", mdPath.c_str());
    plotBenchReport(jsonPath, o.out);
  }
  for (const Row& r : rows)
    if (!r.exact) {
      std::fprintf(stderr, "deepimage: error: %s on %s %s is not exact%s\n", rowLabel(r).c_str(),
                   r.scene.c_str(), r.view.c_str(),
                   gl ? " (the GL image disagrees with the CPU reference)" : "");
      return 1;
    }
  return 0;
}

}  // namespace

CommandRun addBenchCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "bench", "Measure capture and resolve for a grid of techniques x views x LFB layouts");
  auto o = std::make_shared<BenchOptions>();
  cmd->add_option("--scene", o->scenes, "Scenes (comma separated)")->delimiter(',');
  cmd->add_option("--view", o->views, "Views (comma separated; default: each scene's first)")
      ->delimiter(',');
  cmd->add_option("--suite", o->suite,
                  "thesis: power plant v1-v3, atrium v1-v2, hairball fwd/rev, planes fwd/rev");
  cmd->add_option("--size", o->size, "Image size (default 1920x1080)");
  cmd->add_option("--technique", o->techniques,
                  "Techniques (comma separated; default: the thesis's seven)")
      ->delimiter(',');
  cmd->add_option("--layouts", o->layouts, "LFB layouts (comma separated; default linearized)")
      ->delimiter(',');
  cmd->add_option("--repeat", o->repeat, "Timed runs per measurement (default 3)");
  cmd->add_option("--warmup", o->warmup, "Untimed runs first (default 1)");
  cmd->add_option("--threads", o->threads, "Worker threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--json", o->json, "Write every row as JSON");
  cmd->add_option("--markdown", o->markdown, "Write the tables as Markdown");
  cmd->add_option("--max-memory", o->lfb.maxMemory, "LFB memory budget, e.g. 8G");
  cmd->add_option("--table", o->table,
                  "techniques (Tables 5.2/5.3, default) or lfb (Table 3.1: capture stages and "
                  "memory per layout; use --layouts all)");
  cmd->add_option("--out", o->out,
                  "Report folder: bench.json, bench.md and PNG plots of every table (Tables "
                  "5.2/5.3 with the peers, Fig 3.11 LFB time, Fig 3.12 sort kernels, Fig 4.6 "
                  "histograms)");
  cmd->add_flag("--embree", o->embree,
                "--table techniques: add the Embree peer's row (EMBREE): every hit of one ray "
                "per pixel, BVH build included (always in --out reports)");
  cmd->add_option("--backend", o->backend,
                  "cpu (default) or gl: time the OpenGL backend with GPU timer queries, each "
                  "image checked against the CPU reference")
      ->check(CLI::IsMember({"cpu", "gl"}));
  cmd->add_option("--gl-resolve", o->glResolve,
                  "--backend gl: where each resolve runs, fragment (default), compute, or "
                  "fragment,compute to time both side by side")
      ->delimiter(',')
      ->check(CLI::IsMember({"fragment", "compute"}));
  cmd->add_flag("-q,--quiet", o->quiet, "No progress line");
  o->overrides.add(*cmd);
  return [o, cmd] {
    if (o->backend != "gl" && cmd->get_option("--gl-resolve")->count() > 0)
      throw Error("--gl-resolve applies to --backend gl only");
    return runBench(*o);
  };
}

}  // namespace deepimage::cli
