#include "RenderGl.h"

#include <chrono>
#include <cstdio>

#include "Progress.h"
#include "deepimage/DeepExr.h"
#include "deepimage/DepthComplexity.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"

namespace deepimage::cli {

void checkGlRenderOptions(LfbLayout layout, const ResolveOptions& resolve, int threads) {
  checkGlSupport(layout, resolve);
  if (threads)
    throw Error("--threads sets CPU worker threads and has no meaning with --backend gl");
}

int renderGl(const Scene& scene, const View& view, const GlRenderOptions& options,
             const GlRenderOutputs& outputs, StageTable& stages) {
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  };
  Progress progress(!outputs.quiet);
  const auto total = Clock::now();
  auto t = Clock::now();
  progress.stage("creating the OpenGL context");
  GlRenderer renderer;
  stages.add("create GL context", ms(t));
  progress.stage(std::string("rendering into the ") + toString(options.layout) + " LFB on the GPU");
  // Programs compile on first use, on the CPU, outside the GPU timer queries; the wall total
  // includes them.
  GlFrame frame = renderer.capture(scene, view, options);
  for (const StageTime& s : frame.lfb.stages) stages.add("capture: " + s.stage, s.ms);
  if (!outputs.deepOut.empty()) {
    // Before the resolve: RBS-G sorts the lists in place, and the file is sorted anyway.
    progress.stage("writing " + outputs.deepOut);
    stages.timed("write deep image (read back from the GPU)", [&] {
      writeDeepExr(outputs.deepOut, renderer.readDeepImage(options, frame),
                   DeepExrOptions{outputs.deepHalf});
    });
  }
  renderer.resolve(scene.background, options, frame);
  for (const StageTime& s : frame.resolve.stages) stages.add("resolve: " + s.stage, s.ms);
  if (!outputs.image.empty()) {
    progress.stage("writing " + outputs.image);
    stages.timed("write", [&] { writeImage(outputs.image, frame.image); });
  }
  stages.add("total (wall)", ms(total));
  progress.done();

  const DepthComplexity dc = summarizeDepthComplexity(frame.counts);
  std::printf("scene %s, view %s, %dx%d, GL backend (%s), %s LFB, %s, %s resolve\n",
              scene.name.c_str(), view.name.c_str(), options.width, options.height,
              renderer.description().c_str(), toString(options.layout),
              options.resolve.technique.name().c_str(), toString(options.resolveStage));
  printTriangles(frame.lfb.raster);
  printDepthComplexity(dc);
  printLfbNotes(frame.lfb);
  printResolveNotes(frame.resolve, options.resolve.technique);
  stages.print();
  std::printf("(GPU stages timed with GL timer queries; read-backs and allocation on the CPU)\n");
  if (outputs.memory) printMemory(frame.lfb.memory);
  if (!outputs.statsJson.empty()) {
    RasterOptions raster;
    raster.width = options.width;
    raster.height = options.height;
    raster.shading = options.shading;
    raster.cull = options.cull;
    writeStatsJson(outputs.statsJson, scene.name, view.name, raster, frame.lfb, dc, stages,
                   {"gl", options.resolve.technique.name(), renderer.description(),
                    toString(options.resolveStage)});
    std::printf("wrote %s\n", outputs.statsJson.c_str());
  }
  if (!outputs.deepOut.empty()) std::printf("wrote %s\n", outputs.deepOut.c_str());
  if (!outputs.image.empty()) std::printf("wrote %s\n", outputs.image.c_str());
  return 0;
}

}  // namespace deepimage::cli
