// deepimage flatten: composite a deep OpenEXR file into a flat image, in float from the
// samples as the file has them (HDR and half colour kept), a band of rows at a time. An EXR
// keeps the file's data and display windows; a PNG covers the display window, background where
// the data window has no pixels.
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "CommandSupport.h"
#include "Commands.h"
#include "Progress.h"
#include "deepimage/Composite.h"
#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"

namespace deepimage::cli {
namespace {

struct FlattenOptions {
  std::string input;
  std::string output;
  std::string background = "0,0,0,0";
  std::string maxMemory;
  int level = 0;
  bool quiet = false;
};

// "r,g,b,a": four finite numbers, used as compositeOver uses its background: as given.
glm::vec4 parseBackground(const std::string& text) {
  const Error bad("--background: expected four numbers r,g,b,a, got '" + text + "'");
  std::vector<std::string> parts;
  std::istringstream in(text);
  for (std::string part; std::getline(in, part, ',');) parts.push_back(part);
  if (parts.size() != 4 || text.back() == ',') throw bad;
  glm::vec4 c(0.0f);
  for (int i = 0; i < 4; ++i) {
    size_t used = 0;
    try {
      c[i] = std::stof(parts[size_t(i)], &used);
    } catch (const std::exception&) {
      throw bad;
    }
    if (used != parts[size_t(i)].size() || !std::isfinite(c[i])) throw bad;
  }
  return c;
}

// The flattened data window placed in the display window, for formats without windows.
Image overDisplayWindow(const Image& flat, const DeepReadReport& r, glm::vec4 background) {
  const PixelWindow& display = r.displayWindow;
  if (display.width64() > kDeepExrMaxDimension || display.height64() > kDeepExrMaxDimension)
    throw Error("the display window " + describe(display) + " is over " +
                std::to_string(kDeepExrMaxDimension) +
                " pixels on a side: write .exr, which keeps the data window");
  Image out(display.width(), display.height(), background);
  const PixelWindow both = intersectionOf(r.dataWindow, display);
  for (int y = both.minY; y <= both.maxY; ++y)
    for (int x = both.minX; x <= both.maxX; ++x)
      out.at(x - display.minX, y - display.minY) =
          flat.at(x - r.dataWindow.minX, y - r.dataWindow.minY);
  return out;
}

int runFlatten(const FlattenOptions& o) {
  const ImageFormat format = imageFormatFor(o.output);  // refused before reading anything
  checkOutputs({{"output", o.output, ""}}, {o.input});
  const glm::vec4 background = parseBackground(o.background);
  DeepReadOptions read;
  if (!o.maxMemory.empty()) read.maxMemoryBytes = parseBytes(o.maxMemory);
  read.part = o.level;
  Progress progress(!o.quiet);
  progress.stage("flattening " + o.input);
  read.progress = [&progress](double f) { progress.fraction(f); };
  DeepReadReport report;
  const Image flat = flattenDeepExr(o.input, background, &report, read);
  progress.done();
  for (const std::string& note : report.notes)
    std::fprintf(stderr, "deepimage: note: %s\n", note.c_str());
  if (format == ImageFormat::Png)
    writePng(o.output, overDisplayWindow(flat, report, background));
  else
    writeExr(o.output, flat, report.dataWindow, report.displayWindow);
  std::printf("wrote %s (%dx%d, data window %s, %llu samples)\n", o.output.c_str(),
              format == ImageFormat::Png ? report.displayWindow.width() : flat.width,
              format == ImageFormat::Png ? report.displayWindow.height() : flat.height,
              describe(report.dataWindow).c_str(), static_cast<unsigned long long>(report.samples));
  return 0;
}

}  // namespace

CommandRun addFlattenCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("flatten", "Composite a deep OpenEXR file into a PNG or EXR");
  auto o = std::make_shared<FlattenOptions>();
  cmd->add_option("input", o->input, "A deep OpenEXR file")->required();
  cmd->add_option("output", o->output, "The flat image (.png or .exr)")->required();
  cmd->add_option("--background", o->background, "Background colour r,g,b,a (default 0,0,0,0)");
  cmd->add_option("--max-memory", o->maxMemory,
                  "Memory the flat image may take, e.g. 8G (default: 3/4 of this machine's)");
  cmd->add_option("--level", o->level,
                  "The level of a `deepimage mipmap` file (its part; default 0)");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress line");
  return [o] { return runFlatten(*o); };
}

}  // namespace deepimage::cli
