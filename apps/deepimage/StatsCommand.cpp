// deepimage stats: depth complexity of a scene view (thesis Fig 3.9, 4.5, 4.6): totals, a
// histogram on a log scale, a CSV of it and a false-colour picture.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "CommandSupport.h"
#include "Commands.h"
#include "Progress.h"
#include "Report.h"
#include "deepimage/DeepExr.h"
#include "deepimage/DepthComplexity.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#include "deepimage/Rasterizer.h"
#include "SceneOverrides.h"

namespace deepimage::cli {
namespace {

struct StatsOptions {
  std::string scene;
  std::string view;
  std::string size;
  std::string histogram;
  std::string dcImage;
  uint32_t scale = 0;
  int threads = 0;
  bool quiet = false;
  SceneOverrides overrides;
};

// Pixels per power-of-two interval of depth complexity, with a bar on a log scale.
void printHistogram(const std::vector<uint64_t>& histogram) {
  std::printf("%-14s %12s  %s\n", "fragments", "pixels", "(log scale)");
  uint64_t most = 1;
  std::vector<std::pair<std::string, uint64_t>> rows;
  rows.push_back({"0", histogram.empty() ? 0 : histogram[0]});
  for (uint64_t lo = 1; lo < histogram.size(); lo *= 2) {
    const uint64_t hi = std::min<uint64_t>(2 * lo - 1, histogram.size() - 1);
    uint64_t n = 0;
    for (uint64_t i = lo; i <= hi; ++i) n += histogram[i];
    rows.push_back(
        {lo == hi ? std::to_string(lo) : std::to_string(lo) + "-" + std::to_string(hi), n});
  }
  for (auto& r : rows) most = std::max(most, r.second);
  for (auto& [label, n] : rows) {
    const int bar = n ? 1 + int(40.0 * std::log10(double(n)) / std::log10(double(most) + 1)) : 0;
    std::printf("%-14s %12s  %s\n", label.c_str(), withCommas(n).c_str(),
                std::string(size_t(bar), '#').c_str());
  }
}

int runStats(const StatsOptions& o) {
  if (!o.dcImage.empty()) imageFormatFor(o.dcImage);
  checkOutputs({{"--histogram", o.histogram, ".csv"}, {"--dc-image", o.dcImage, ""}}, {o.scene});
  std::optional<Size> size;
  if (!o.size.empty()) size = parseSize(o.size);
  o.overrides.check();
  Progress progress(!o.quiet);
  std::vector<uint32_t> counts;
  int width = 0, height = 0;
  const std::filesystem::path asFile(o.scene);
  if (asFile.extension() == ".exr") {
    // A deep OpenEXR file: its sample counts are its depth complexity.
    if (!o.view.empty() || size) throw Error("--view and --size do not apply to a deep file");
    // Only the counts are read: memory does not grow with the samples.
    progress.stage("reading the sample counts of " + o.scene);
    DeepReadOptions read;
    read.progress = [&progress](double f) { progress.fraction(f); };
    DeepReadReport report;
    readDeepExrCounts(
        asFile,
        [&](int, std::span<const uint32_t> row) {
          counts.insert(counts.end(), row.begin(), row.end());
        },
        &report, read);
    progress.done();
    width = report.dataWindow.width();
    height = report.dataWindow.height();
    std::printf("deep file %s, %dx%d\n", o.scene.c_str(), width, height);
  } else {
    progress.stage("loading " + o.scene);
    Scene scene = loadScene(o.scene, DataPaths::fromEnvironment());
    o.overrides.apply(scene);
    const View& view = findView(scene, o.view);
    RasterOptions raster;
    raster.width = width = size ? size->width : scene.defaultWidth;
    raster.height = height = size ? size->height : scene.defaultHeight;
    raster.threads = o.threads;
    raster.progress = [&progress](double f) { progress.fraction(f); };
    progress.stage("counting fragments");
    DepthComplexityCounter counter;
    const RasterStats rs = rasterize(scene, view, raster, counter);
    progress.done();
    counts = counter.counts();
    std::printf("scene %s, view %s, %dx%d\n", scene.name.c_str(), view.name.c_str(), width, height);
    printTriangles(rs);
  }
  const DepthComplexity dc = summarizeDepthComplexity(counts);
  const std::vector<uint64_t> histogram = depthHistogram(counts);
  printDepthComplexity(dc);
  printHistogram(histogram);
  if (!o.histogram.empty()) {
    writeHistogramCsv(o.histogram, histogram);
    std::printf("wrote %s\n", o.histogram.c_str());
  }
  if (!o.dcImage.empty()) {
    writeImage(o.dcImage, depthComplexityImage(counts, width, height, o.scale));
    std::printf("wrote %s (false colour, 0 to %u fragments)\n", o.dcImage.c_str(),
                o.scale ? o.scale : dc.peak);
  }
  return 0;
}

}  // namespace

CommandRun addStatsCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("stats",
                                 "Depth complexity of a scene view: totals, histogram, "
                                 "false-colour image");
  auto o = std::make_shared<StatsOptions>();
  cmd->add_option("--scene", o->scene,
                  "A built-in scene, a scene file, or a deep OpenEXR file (.exr)")
      ->required();
  cmd->add_option("--view", o->view, "A named view (default: the scene's first)");
  cmd->add_option("--size", o->size, "Image size WIDTHxHEIGHT (default: the scene's)");
  cmd->add_option("--threads", o->threads, "Worker threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--histogram", o->histogram, "Write the histogram as CSV");
  cmd->add_option("--dc-image", o->dcImage, "Write a false-colour depth complexity image");
  cmd->add_option("--scale", o->scale,
                  "Fragments at the top of the colour ramp (default: the peak), e.g. MAX_FRAGS");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress line");
  o->overrides.add(*cmd);
  return [o] { return runStats(*o); };
}

}  // namespace deepimage::cli
