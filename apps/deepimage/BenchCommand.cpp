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

#include "BenchApproxTable.h"
#include "BenchDofTable.h"
#include "BenchFormat.h"
#include "BenchMeasure.h"
#include "BenchPeers.h"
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
  PeerOptions peers;
  int spp = 64;  // --table dof: the reference's lens samples
  bool quiet = false;
  std::string backend = "cpu";
  std::vector<std::string> glResolve{"fragment"};
  SceneOverrides overrides;
};

// The views of Table 5.2, in its column order.
std::vector<std::pair<std::string, std::string>> thesisSuite() {
  return {{"powerplant", "v1"}, {"powerplant", "v2"}, {"powerplant", "v3"},
          {"atrium", "v1"},     {"atrium", "v2"},     {"hairball", "fwd"},
          {"hairball", "rev"},  {"planes", "fwd"},    {"planes", "rev"}};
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
  if (o.table == "approx") {  // issue 21: BenchApproxTable.cpp
    if (o.backend != "cpu" || o.peers.embree || o.peers.visibility || o.peers.glPeer)
      throw Error(
          "--table approx runs on the CPU backend (no --backend gl, no --embree, --visibility "
          "or --gl-peer)");
    return runApproxTable({views, size.width, size.height, o.warmup, o.repeat, o.threads,
                           o.techniques, o.json, o.markdown, o.out, &o.overrides, o.quiet});
  }
  const bool report = !o.out.empty();
  if (o.table == "dof" && !report)
    return runDofBench({views,
                        size.width,
                        size.height,
                        o.threads,
                        o.spp,
                        {o.warmup, o.repeat},
                        o.json,
                        o.markdown,
                        o.quiet});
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
    throw Error("--table '" + o.table + "': techniques, lfb, dof or approx");
  const BackendInfo& info = findBackend(o.backend);
  const BenchPolicy policy = benchPolicy(info.kind);
  if (info.kind == BackendKind::Gl) {
    if (o.threads) throw Error("--threads has no meaning with --backend gl");
    if (report)
      throw Error(
          "--out reports the CPU backend beside its peers; with --backend gl use --json and "
          "--markdown");
  }
  o.peers.check(info.kind);
  // The backend under test; the CPU's is also the reference every other backend is held to.
  const std::unique_ptr<Backend> cpu = makeBackend(BackendKind::Cpu);
  const std::unique_ptr<Backend> measured =
      info.kind == BackendKind::Cpu ? nullptr : makeBackend(info.kind);
  Backend& backend = measured ? *measured : *cpu;
  std::vector<GlResolveStage> glStages;
  for (const std::string& name : o.glResolve) {
    const GlResolveStage stage = parseGlResolveStage(name);
    if (std::find(glStages.begin(), glStages.end(), stage) == glStages.end())
      glStages.push_back(stage);
  }
  Progress progress(!o.quiet);
  const DataPaths data = DataPaths::fromEnvironment();
  BenchResults results;
  std::map<std::string, Scene> scenes;
  std::map<BackendKind, std::unique_ptr<Backend>> peers;
  const Repeats repeats{o.warmup, o.repeat};
  for (const auto& [scenePath, viewName] : views) {
    progress.stage("loading " + scenePath);
    if (!scenes.count(scenePath)) {
      Scene loaded = loadScene(scenePath, data);
      o.overrides.apply(loaded);
      scenes.emplace(scenePath, std::move(loaded));
    }
    const Scene& scene = scenes.at(scenePath);
    // Tables name a scene file by its stem, as they name a library scene.
    const std::string sceneName =
        isLibraryScene(scenePath) ? scenePath : std::filesystem::path(scenePath).stem().string();
    const View& view = findView(scene, viewName);
    FrameOptions frame;
    frame.width = size.width;
    frame.height = size.height;
    frame.threads = o.threads;
    frame.lfb = o.lfb.options();
    for (LfbLayout layout : layouts) {
      const RowNames names{sceneName, view.name, toString(layout)};
      const std::string label = sceneName + " " + view.name + " " + toString(layout);
      frame.layout = layout;
      if (!policy.sharedCapture) {
        // The CPU's reference image, once per view and layout, checks every frame.
        progress.stage("CPU reference for " + label);
        const Reference reference = captureReference(*cpu, scene, view, frame);
        if (o.table == "lfb") {
          for (const GlResolveStage where : glStages) {
            const std::string columnLabel = rowLabel(label, toString(where));
            progress.stage("GL " + columnLabel);
            frame.glResolve = where;
            results.lfbColumns.push_back(
                measureLfbColumn(backend, scene, view, frame, repeats, columnLabel, names));
          }
          continue;
        }
        progress.stage("GL " + label);
        for (BenchRow& row : measureFrames(backend, scene, view, frame, techniques, glStages,
                                           repeats, names, reference))
          results.rows.push_back(std::move(row));
        continue;
      }
      progress.stage("capturing " + label);
      if (o.table == "lfb") {
        results.lfbColumns.push_back(
            measureLfbColumn(backend, scene, view, frame, repeats, label, names));
        continue;
      }
      Reference reference;
      for (BenchRow& row :
           measureSharedCapture(backend, scene, view, frame, techniques, repeats, names, reference))
        results.rows.push_back(std::move(row));
      if (report && layout == layouts.front())
        results.histograms.push_back({sceneName, view.name, depthHistogram(reference.counts)});
      if (layout == layouts.front())  // the peer rows, in the first layout's column
        measurePeerRows({o.peers, report, *cpu, peers, scene, scenePath, view, frame, techniques,
                         repeats, names, reference.image, o.overrides, o.lfb, progress},
                        results.rows);
    }
    if (report) {
      // Fig 3.11: every layout on this view, capture stages and one resolve.
      for (LfbLayout layout : kAllLfbLayouts) {
        const RowNames names{sceneName, view.name, toString(layout)};
        progress.stage("capturing " + sceneName + " " + view.name + " " + toString(layout));
        frame.layout = layout;
        results.lfbColumns.push_back(
            measureLfbColumn(backend, scene, view, frame, repeats,
                             sceneName + " " + view.name + " " + toString(layout), names));
      }
    }
  }
  if (report) {
    progress.stage("sort kernels against depth complexity");
    results.sortSweep = measureSortKernels(std::max(3, o.repeat));
  }
  progress.done();

  const BenchSetup setup{
      size.width, size.height, info.name, backend.device(), threadCount(o.threads),
      o.warmup,   o.repeat};
  std::string md = o.table == "lfb" ? lfbTable(results.lfbColumns) : markdownTables(results.rows);
  if (report) md += "\n" + lfbTable(results.lfbColumns) + "\n" + sortSweepTable(results.sortSweep);
  if (info.kind == BackendKind::Gl)
    std::printf("deepimage bench: %dx%d, GL backend (%s), %d warm-up + %d timed runs each\n\n%s",
                size.width, size.height, setup.device.c_str(), o.warmup, o.repeat, md.c_str());
  else
    std::printf("deepimage bench: %dx%d, %d threads, %d warm-up + %d timed runs each\n\n%s",
                size.width, size.height, setup.threads, o.warmup, o.repeat, md.c_str());
  const std::string jsonPath =
      report ? (std::filesystem::path(o.out) / "bench.json").string() : o.json;
  const std::string mdPath =
      report ? (std::filesystem::path(o.out) / "bench.md").string() : o.markdown;
  if (!mdPath.empty())
    writeTextFile(mdPath, report ? reportHeader(setup) + md + figureLinks() : md);
  if (!jsonPath.empty()) {
    writeTextFile(jsonPath, benchJson(setup, results).dump(2) + "\n");
    std::printf("\nwrote %s\n", jsonPath.c_str());
  }
  if (report) {
    std::printf("wrote %s\n", mdPath.c_str());
    plotBenchReport(jsonPath, o.out);
  }
  for (const BenchRow& r : results.rows)
    if (!r.exact) {
      std::fprintf(
          stderr, "deepimage: error: %s on %s %s is not exact%s\n", rowLabel(r).c_str(),
          r.scene.c_str(), r.view.c_str(),
          info.kind == BackendKind::Gl ? " (the GL image disagrees with the CPU reference)" : "");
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
                  "techniques (Tables 5.2/5.3, default), lfb (Table 3.1: capture stages and "
                  "memory per layout; use --layouts all), dof (Table 8.1: depth of field "
                  "against the ray-traced reference) or approx (approximate OIT against the "
                  "exact resolve; --technique then names approximations)");
  cmd->add_option("--spp", o->spp, "--table dof: the reference's lens samples (default 64)")
      ->check(CLI::Range(1, 1 << 20));
  cmd->add_option("--out", o->out,
                  "Report folder: bench.json, bench.md and PNG plots of every table (Tables "
                  "5.2/5.3 with the peers, Fig 3.11 LFB time, Fig 3.12 sort kernels, Fig 4.6 "
                  "histograms)");
  o->peers.add(*cmd);
  addBackendOption(*cmd, o->backend, {"cpu", "gl"});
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
