// deepimage mipmap: every level of a geometry capture's deep mipmap (thesis 7.6,
// docs/MIPMAP.md), 0 (the input) to 1x1, into one multi-part deep OpenEXR file, part i level i.
// The baselines in the same form: --discard (every other pixel) and --regular (composite, then
// box-filter). `info` lists the levels; `flatten --level` and `reproject --level` read one.
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "CommandSupport.h"
#include "Commands.h"
#include "Progress.h"
#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"
#include "mipmap/MipmapFile.h"
#include "sampling/Connect.h"

namespace deepimage::cli {
namespace {

struct MipmapCliOptions {
  std::string input;
  std::string output;
  std::string mode = "2d";
  bool modeGiven = false;
  bool discard = false;
  bool regular = false;
  std::string connect = "half-vector";
  int maxFragments = 16;
  int threads = 0;
  bool quiet = false;
};

int runMipmap(const MipmapCliOptions& o) {
  // Everything that can be refused is refused before reading the file or writing anything.
  checkOutputs({{"-o", o.output, ".exr"}}, {o.input});
  if (o.discard && o.regular) throw Error("--discard and --regular are two baselines: give one");
  if ((o.discard || o.regular) && o.modeGiven)
    throw Error("--mode builds a deep mipmap; --discard and --regular are baselines without one");
  mipmap::MipmapMethod method = mipmap::MipmapMethod::Discard;
  if (o.regular) method = mipmap::MipmapMethod::Regular;
  if (!o.discard && !o.regular)
    method = mipmap::parseSamplingMode(o.mode) == mipmap::SamplingMode::TwoD
                 ? mipmap::MipmapMethod::TwoD
                 : mipmap::MipmapMethod::ThreeD;
  mipmap::MipmapOptions options;
  options.connect = sampling::connectParamsFor(sampling::parseConnectMethod(o.connect));
  if (o.maxFragments < 1 || o.maxFragments > mipmap::PixelFragments::kMaxCapacity)
    throw Error("--max-fragments must be 1 to " +
                std::to_string(mipmap::PixelFragments::kMaxCapacity) + ", not " +
                std::to_string(o.maxFragments));
  options.maxFragments = o.maxFragments;
  if (o.threads < 0) throw Error("--threads must be 0 (all) or more");
  options.threads = o.threads;

  Progress progress(!o.quiet);
  progress.stage("reading " + o.input);
  DeepReadOptions read;
  read.progress = [&progress](double f) { progress.fraction(f); };
  DeepReadReport report;
  std::vector<uint32_t> normals;
  const DeepImage image = readDeepExr(o.input, normals, &report, read);
  if (report.parts > 1)
    throw FileError(o.input, "has " + std::to_string(report.parts) +
                                 " parts (a mipmap already?): give a single capture");
  if (method != mipmap::MipmapMethod::Regular) {
    if (!report.camera)
      throw FileError(o.input,
                      "has no capture camera (deepimage: attributes); write it with "
                      "`deepimage render --deep-out`");
    if (!report.normals || (normals.empty() && image.fragmentCount() > 0))
      throw FileError(o.input,
                      std::string("has no usable normals (") +
                          (report.normals ? "volume samples or no camera" : "no N.X, N.Y, N.Z") +
                          "); write it with `deepimage render --deep-out`");
  }
  if (report.dataWindow.minX != report.displayWindow.minX ||
      report.dataWindow.minY != report.displayWindow.minY ||
      report.dataWindow.width() != report.displayWindow.width() ||
      report.dataWindow.height() != report.displayWindow.height())
    throw FileError(o.input, "its data window is not its display window (a crop): give a capture");

  progress.stage("building the " + std::string(mipmap::mipmapMethodName(method)) + " levels");
  const auto t0 = std::chrono::steady_clock::now();
  const std::vector<mipmap::MipmapFileLevel> levels =
      mipmap::mipmapFileLevels(image, normals, report.camera, method, options);
  const double buildMs =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  progress.stage("writing " + o.output);
  mipmap::writeMipmapExr(o.output, levels, method);
  progress.done();
  if (!o.quiet) {
    std::printf("%s: %s mipmap of %s, %zu levels in %.1f ms\n", o.output.c_str(),
                std::string(mipmap::mipmapMethodName(method)).c_str(), o.input.c_str(),
                levels.size(), buildMs);
    for (size_t i = 0; i < levels.size(); ++i)
      std::printf("  level %zu: %dx%d, %llu fragments\n", i, levels[i].image.width(),
                  levels[i].image.height(),
                  static_cast<unsigned long long>(levels[i].image.fragmentCount()));
  }
  return 0;
}

}  // namespace

CommandRun addMipmapCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "mipmap", "Every level of a deep image's mipmap (or a baseline's) into one deep EXR");
  auto o = std::make_shared<MipmapCliOptions>();
  cmd->add_option("input", o->input,
                  "A deep OpenEXR geometry capture (render --deep-out: normals and camera)")
      ->required();
  cmd->add_option("-o,--output", o->output, "The mipmap: a multi-part deep .exr, part i level i")
      ->required();
  auto* mode = cmd->add_option(
      "--mode", o->mode, "2d (default; read front-on: coverage into alpha) or 3d (from any view)");
  cmd->add_flag("--discard", o->discard, "Baseline: keep each 2x2 tile's top-left pixel");
  cmd->add_flag("--regular", o->regular, "Baseline: composite, then box-filter 2x2");
  cmd->add_option("--connect", o->connect,
                  "Connect function of the 2x2 sweep: half-vector (default), depth, normal, "
                  "depth-normal, mark97, frey13");
  cmd->add_option("--max-fragments", o->maxFragments, "Fragments a level pixel keeps (1 to 16)");
  cmd->add_option("--threads", o->threads, "Threads (default 0: all)");
  cmd->add_flag("-q,--quiet", o->quiet, "Print nothing but errors");
  return [o, mode] {
    o->modeGiven = mode->count() > 0;
    return runMipmap(*o);
  };
}

}  // namespace deepimage::cli
