// deepimage render: capture every fragment of a scene view into an LFB, resolve it exactly,
// write the image, and say what it cost.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "CommandSupport.h"
#include "Commands.h"
#include "LfbOptionsCli.h"
#include "Progress.h"
#include "RenderEmbree.h"
#include "RenderGl.h"
#include "Report.h"
#include "SceneOverrides.h"
#include "deepimage/ApproxOit.h"
#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#include "deepimage/Lfb.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Technique.h"

namespace deepimage::cli {
namespace {

struct RenderOptions {
  std::string backend = "cpu";
  std::string bvhQuality = "medium";
  std::string scene;
  std::string view;
  std::string size;
  std::string output;
  std::string statsJson;
  std::string deepOut;
  bool deepHalf = false;
  int threads = 0;
  std::string shading = "lit";
  std::string cull = "none";
  LfbCliOptions lfb;
  std::string technique = "BMA-RBS-L";
  bool presort = false;
  std::string composite = "over";
  float earlyExit = 0.0f;
  uint32_t maxFrags = 0;
  bool stats = false;
  bool quiet = false;
  std::string glInterpolation = "exact";
  std::string glResolve = "fragment";
  SceneOverrides overrides;
};

int runRender(const RenderOptions& o) {
  using Clock = std::chrono::steady_clock;
  const auto ms = [](Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  };
  // Check everything that can be checked before any work: a typo costs nothing, writes nothing.
  if (!o.output.empty()) imageFormatFor(o.output);
  checkOutputs({{"-o", o.output, ""},
                {"--deep-out", o.deepOut, ".exr"},
                {"--stats-json", o.statsJson, ".json"}},
               {o.scene});
  if (!std::isfinite(o.earlyExit)) throw Error("--early-exit: expected a number in [0, 0.99]");
  std::optional<Size> size;
  if (!o.size.empty()) size = parseSize(o.size);
  o.overrides.check();
  const LfbLayout layout = o.lfb.parsedLayout();
  const LfbOptions lfbOptions = o.lfb.options();
  ResolveOptions resolve;
  // Approximate OIT (issue 21): CPU only, on fragments in arrival order (the linearized LFB's).
  std::optional<ApproxTechnique> approx;
  if (isApproxTechnique(o.technique)) approx = parseApproxTechnique(o.technique);
  if (approx && o.backend != "cpu")
    throw Error("--technique " + approx->name() + " runs on --backend cpu only");
  if (approx && layout != LfbLayout::Linearized)
    throw Error("--technique " + approx->name() +
                " reads fragments in arrival order, which only --lfb linearized keeps");
  if (approx && (o.presort || o.maxFrags > 0 || o.earlyExit > 0.0f || o.composite != "over"))
    throw Error("--presort, --max-frags, --composite and --early-exit apply to exact techniques");
  resolve.technique = approx ? Technique{} : parseTechnique(o.technique);
  resolve.technique.presort = resolve.technique.presort || o.presort;
  resolve.op = o.composite == "under" ? CompositeOperator::Under : CompositeOperator::Over;
  resolve.earlyExitVisibility = o.earlyExit;
  resolve.maxFrags = o.maxFrags;
  resolve.threads = o.threads;
  if (o.earlyExit > 0.0f && resolve.op == CompositeOperator::Over)
    throw Error("--early-exit needs --composite under (front to back)");
  const Shading shading = o.shading == "unlit"    ? Shading::Unlit
                          : o.shading == "uv"     ? Shading::Uv
                          : o.shading == "normal" ? Shading::Normal
                                                  : Shading::Lit;
  const CullMode cull = o.cull == "back"    ? CullMode::Back
                        : o.cull == "front" ? CullMode::Front
                                            : CullMode::None;
  if (o.backend == "embree") {
    return runRenderEmbree({o.scene, o.view, size, o.output, o.statsJson, o.deepOut, o.deepHalf,
                            o.threads, shading, cull, resolve.op, o.earlyExit, o.quiet,
                            o.bvhQuality, o.overrides});
  }
  if (o.backend == "gl") checkGlRenderOptions(layout, resolve, o.threads);

  Progress progress(!o.quiet);
  StageTable stages;
  const auto total = Clock::now();
  auto t = Clock::now();
  progress.stage("loading " + o.scene);
  Scene scene = loadScene(o.scene, DataPaths::fromEnvironment());
  o.overrides.apply(scene);
  const View& view = findView(scene, o.view);
  stages.add("load scene", ms(t));

  RasterOptions raster;
  raster.width = size ? size->width : scene.defaultWidth;
  raster.height = size ? size->height : scene.defaultHeight;
  raster.threads = o.threads;
  raster.shading = shading;
  raster.cull = cull;
  raster.progress = [&progress](double f) { progress.fraction(f); };
  if (o.backend == "gl") {
    progress.done();
    GlRenderOptions gl{raster.width,
                       raster.height,
                       raster.cull,
                       raster.shading,
                       layout,
                       lfbOptions,
                       resolve,
                       o.glInterpolation == "exact",
                       parseGlResolveStage(o.glResolve)};
    return renderGl(scene, view, gl,
                    {o.output, o.statsJson, o.deepOut, o.deepHalf, o.stats, o.quiet}, stages);
  }

  progress.stage(std::string("capturing into the ") + toString(layout) + " LFB");
  const auto lfb = makeLfb(layout, lfbOptions);
  const LfbStats lfbStats = captureLfb(*lfb, scene, view, raster);
  for (const StageTime& s : lfbStats.stages) stages.add("capture: " + s.stage, s.ms);

  if (!o.deepOut.empty()) {
    // Before the resolve: RBS-G sorts the LFB in place, and the file is sorted anyway.
    progress.stage("writing " + o.deepOut);
    stages.timed("write deep image",
                 [&] { writeDeepExr(o.deepOut, lfb->toDeepImage(), DeepExrOptions{o.deepHalf}); });
  }

  t = Clock::now();
  const std::string techniqueName = approx ? approx->name() : resolve.technique.name();
  progress.stage("resolving with " + techniqueName);
  ResolveStats rstats;
  if (approx) {  // WBOIT's eq 10 weighs by window-space depth, over the view's depth range
    approx->nearPlane = view.camera.nearPlane;
    approx->farPlane = view.camera.farPlane;
  }
  const Image image = approx ? resolveApprox(lfb->toDeepImage(), scene.background, *approx)
                             : resolveLfb(*lfb, scene.background, resolve, &rstats);
  if (approx) rstats.stages.push_back({"approximate resolve", ms(t)});
  for (const StageTime& st : rstats.stages) stages.add("resolve: " + st.stage, st.ms);

  if (!o.output.empty()) {
    progress.stage("writing " + o.output);
    stages.timed("write", [&] { writeImage(o.output, image); });
  }
  stages.add("total", ms(total));
  progress.done();

  const DepthComplexity dc = lfbDepthComplexity(*lfb);
  std::printf("scene %s, view %s, %dx%d, %d thread%s, %s LFB, %s\n", scene.name.c_str(),
              view.name.c_str(), raster.width, raster.height, threadCount(o.threads),
              threadCount(o.threads) == 1 ? "" : "s", toString(layout), techniqueName.c_str());
  printTriangles(lfbStats.raster);
  printDepthComplexity(dc);
  printLfbNotes(lfbStats);
  if (!approx) printResolveNotes(rstats, resolve.technique);
  stages.print();
  if (o.stats) printMemory(lfbStats.memory);
  if (!o.statsJson.empty()) {
    writeStatsJson(o.statsJson, scene.name, view.name, raster, lfbStats, dc, stages,
                   {"cpu", techniqueName, "", ""});
    std::printf("wrote %s\n", o.statsJson.c_str());
  }
  if (!o.deepOut.empty()) std::printf("wrote %s\n", o.deepOut.c_str());
  if (!o.output.empty()) std::printf("wrote %s\n", o.output.c_str());
  return 0;
}

}  // namespace

CommandRun addRenderCommand(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("render", "Render a scene view with exact order-independent transparency");
  auto o = std::make_shared<RenderOptions>();
  cmd->add_option("--scene", o->scene,
                  "A built-in scene (see `deepimage scenes`) or a file: "
                  "OBJ, PLY, glTF/GLB or a JSON scene")
      ->required();
  cmd->add_option("--backend", o->backend,
                  "cpu (default): rasterize into an LFB and resolve it; gl: the same on OpenGL "
                  "4.5 through headless EGL; embree: the Embree peer, every hit of one ray per "
                  "pixel")
      ->check(CLI::IsMember({"cpu", "gl", "embree"}));
  cmd->add_option("--bvh-quality", o->bvhQuality,
                  "--backend embree: Embree's BVH build quality, low, medium (default) or high "
                  "(spatial splits)")
      ->check(CLI::IsMember({"low", "medium", "high"}));
  cmd->add_option("--gl-interpolation", o->glInterpolation,
                  "GL only: exact (default; the CPU rasterizer's arithmetic, bit for bit) or "
                  "native (GL's own interpolation, cheaper)")
      ->check(CLI::IsMember({"exact", "native"}));
  cmd->add_option("--gl-resolve", o->glResolve,
                  "GL only: where the resolve runs, fragment (default; the thesis's full-screen "
                  "pass, BMA through the stencil buffer) or compute (dispatches, BMA through "
                  "per-interval pixel lists; the same image)")
      ->check(CLI::IsMember({"fragment", "compute"}));
  cmd->add_option("--view", o->view, "A named view of the scene (default: its first view)");
  cmd->add_option("--size", o->size, "Image size WIDTHxHEIGHT (default: the scene's)");
  cmd->add_option("--threads", o->threads, "Worker threads (default: all cores)")
      ->check(CLI::Range(1, 1024));
  cmd->add_option("-o,--output", o->output, "Output image, .png or .exr (default: none)");
  cmd->add_option("--shading", o->shading, "Fragment colour: lit (default), unlit, uv, normal")
      ->check(CLI::IsMember({"lit", "unlit", "uv", "normal"}));
  cmd->add_option("--cull", o->cull, "Face culling: none (default), back or front")
      ->check(CLI::IsMember({"none", "back", "front"}));
  o->lfb.add(*cmd);
  cmd->add_option(
      "--technique", o->technique,
      "Resolve technique: BASE-IS, BASE-IMS, BASE-RBS-L, RBS-G, BMA-IS, BMA-IMS, "
      "BMA-RBS-L (default) or REFERENCE, optionally +PRESORT; or an approximation (CPU only): "
      "WBOIT:weight=eq7..eq10, MLAB:k=N, KBUFFER:k=N, AT:nodes=N");
  cmd->add_flag("--presort", o->presort, "Coherent presort templates per 16x16 tile");
  cmd->add_option("--composite", o->composite, "over (back to front, default) or under")
      ->check(CLI::IsMember({"over", "under"}));
  cmd->add_option("--early-exit", o->earlyExit,
                  "Under only: stop a pixel below this visibility (not exact; default off)")
      ->check(CLI::Range(0.0f, 0.99f));
  cmd->add_option("--max-frags", o->maxFrags,
                  "MAX_FRAGS: keep only the nearest N fragments per pixel and report the rest")
      ->check(CLI::Range(1u, 1u << 24));
  cmd->add_flag("--stats", o->stats, "Also print the LFB's memory by part");
  cmd->add_option("--stats-json", o->statsJson, "Write stages, memory and counts as JSON");
  cmd->add_option("--deep-out", o->deepOut,
                  "Also write every fragment as a deep OpenEXR file (premultiplied RGBA, Z)");
  cmd->add_flag("--deep-half", o->deepHalf, "Half-float colour channels in --deep-out");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress line");
  o->overrides.add(*cmd);
  return [o, cmd] {
    if (o->backend == "embree") refuseLfbOnlyOptions(*cmd);
    if (o->backend != "embree" && cmd->get_option("--bvh-quality")->count() > 0)
      throw Error("--bvh-quality applies to --backend embree only");
    for (const char* option : {"--gl-interpolation", "--gl-resolve"})
      if (o->backend != "gl" && cmd->get_option(option)->count() > 0)
        throw Error(std::string(option) + " applies to --backend gl only");
    return runRender(*o);
  };
}

}  // namespace deepimage::cli
