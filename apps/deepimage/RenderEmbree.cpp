#include "RenderEmbree.h"

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "Progress.h"
#include "Report.h"
#include "deepimage/DeepExr.h"
#include "deepimage/DepthComplexity.h"
#include "deepimage/EmbreeRenderer.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"

namespace deepimage::cli {
namespace {

void writeEmbreeStatsJson(const std::string& path, const Scene& scene, const View& view,
                          const EmbreeOptions& options, const EmbreeStats& stats,
                          const DepthComplexity& dc, const StageTable& stages) {
  nlohmann::json j;
  j["scene"] = scene.name;
  j["view"] = view.name;
  j["backend"] = "embree";
  j["width"] = options.width;
  j["height"] = options.height;
  j["threads"] = threadCount(options.threads);
  j["build_quality"] = toString(options.buildQuality);
  j["fragments"] = dc.totalFragments;
  j["peak_depth_complexity"] = dc.peak;
  j["mean_depth_complexity"] = dc.meanOverCovered;
  j["covered_pixels"] = dc.coveredPixels;
  j["triangles"] = stats.triangles;
  j["render_wall_ms"] = stats.renderMs;
  j["build_ms"] = stats.buildMs;
  j["shaded_hits"] = stats.shadedHits;
  j["shade_thread_ms"] = stats.shadeMs * stats.workers;
  for (const StageTime& s : stages.rows())
    j["stages_ms"].push_back({{"stage", s.stage}, {"ms", s.ms}});
  writeTextFile(path, j.dump(2) + "\n");
}

}  // namespace

void refuseLfbOnlyOptions(const CLI::App& render) {
  for (const char* name : {"--lfb", "--technique", "--presort", "--max-memory", "--layers",
                           "--page-size", "--predict", "--max-frags"}) {
    if (render.get_option(name)->count() > 0)
      throw Error(std::string(name) +
                  " does not apply to --backend embree: the Embree peer collects every hit of "
                  "each ray and sorts it itself (no LFB, no technique, no MAX_FRAGS)");
  }
}

int runRenderEmbree(const EmbreeRenderRequest& r) {
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  };
  Progress progress(!r.quiet);
  StageTable stages;
  const auto total = Clock::now();
  auto t = Clock::now();
  progress.stage("loading " + r.scene);
  Scene scene = loadScene(r.scene, DataPaths::fromEnvironment());
  r.overrides.apply(scene);
  const View& view = findView(scene, r.view);
  stages.add("load scene", ms(t));

  EmbreeOptions options;
  options.width = r.size ? r.size->width : scene.defaultWidth;
  options.height = r.size ? r.size->height : scene.defaultHeight;
  options.threads = r.threads;
  options.shading = r.shading;
  options.cull = r.cull;
  options.op = r.op;
  options.earlyExitVisibility = r.earlyExit;
  options.keepDeepImage = !r.deepOut.empty();
  options.buildQuality = r.bvhQuality == "low"    ? EmbreeBuildQuality::Low
                         : r.bvhQuality == "high" ? EmbreeBuildQuality::High
                                                  : EmbreeBuildQuality::Medium;
  options.progress = [&progress](double f) { progress.fraction(f); };

  progress.stage("building the Embree BVH");
  const EmbreeScene embree(scene, options.buildQuality, options.threads);
  stages.add("embree: build BVH", embree.buildMs());
  progress.stage("tracing every hit with Embree");
  const EmbreeResult result = embree.render(view, options);
  const EmbreeStats& s = result.stats;
  stages.add("embree: trace", s.traceMs);
  stages.add("embree: shade", s.shadeMs);
  stages.add("embree: sort", s.sortMs);
  stages.add("embree: composite", s.compositeMs);

  if (result.deep) {
    progress.stage("writing " + r.deepOut);
    stages.timed("write deep image",
                 [&] { writeDeepExr(r.deepOut, *result.deep, DeepExrOptions{r.deepHalf}); });
  }
  if (!r.output.empty()) {
    progress.stage("writing " + r.output);
    stages.timed("write", [&] { writeImage(r.output, result.image); });
  }
  stages.add("total", ms(total));
  progress.done();

  const DepthComplexity dc = summarizeDepthComplexity(result.hitCounts);
  const int threads = threadCount(r.threads);
  std::printf("scene %s, view %s, %dx%d, %d thread%s, Embree peer (BVH build quality %s)\n",
              scene.name.c_str(), view.name.c_str(), options.width, options.height, threads,
              threads == 1 ? "" : "s", toString(options.buildQuality));
  std::printf("triangles: %s in the BVH\n", withCommas(s.triangles).c_str());
  printDepthComplexity(dc);
  stages.print();
  std::printf(
      "embree frame: %.1f ms wall for trace, shade, sort and composite over %d worker%s (stage "
      "times are worker time / workers); the BVH build is apart\n",
      s.renderMs, s.workers, s.workers == 1 ? "" : "s");
  if (r.stats) {
    // Thread time per hit shaded, comparable with `render --stats`'s figure for the rasterizer.
    const double shadeNs = s.shadedHits ? s.shadeMs * s.workers * 1e6 / double(s.shadedHits) : 0.0;
    std::printf("shading: %s hits, %.2f ns per hit (thread time; %s shading)\n",
                withCommas(s.shadedHits).c_str(), shadeNs, options.simdShading ? "SIMD" : "scalar");
    std::printf(
        "static scene (BVH built once, apart): %.1f ms a frame; dynamic (BVH built every "
        "frame): %.1f ms\n",
        s.renderMs, s.renderMs + embree.buildMs());
  }
  if (!r.statsJson.empty()) {
    writeEmbreeStatsJson(r.statsJson, scene, view, options, s, dc, stages);
    std::printf("wrote %s\n", r.statsJson.c_str());
  }
  if (!r.deepOut.empty()) std::printf("wrote %s\n", r.deepOut.c_str());
  if (!r.output.empty()) std::printf("wrote %s\n", r.output.c_str());
  return 0;
}

}  // namespace deepimage::cli
