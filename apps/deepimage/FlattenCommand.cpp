// deepimage flatten: composite a deep OpenEXR file into a flat image, with the same `over`
// arithmetic as every resolve technique, so a flattened file matches a direct render.
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "CommandSupport.h"
#include "Commands.h"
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

int runFlatten(const FlattenOptions& o) {
  imageFormatFor(o.output);  // refuse an unsupported extension before reading anything
  checkOutputs({{"output", o.output, ""}}, {o.input});
  const glm::vec4 background = parseBackground(o.background);
  DeepReadReport report;
  const DeepImage deep = readDeepExr(o.input, &report);  // sorted front to back
  for (const std::string& note : report.notes)
    std::fprintf(stderr, "deepimage: note: %s\n", note.c_str());
  Image image(deep.width(), deep.height());
  for (size_t p = 0; p < deep.pixelCount(); ++p)
    image.pixels[p] = compositeOver(deep.pixel(p), background);
  writeImage(o.output, image);
  std::printf("wrote %s (%dx%d, %llu samples)\n", o.output.c_str(), image.width, image.height,
              static_cast<unsigned long long>(deep.fragmentCount()));
  return 0;
}

}  // namespace

CommandRun addFlattenCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("flatten", "Composite a deep OpenEXR file into a PNG or EXR");
  auto o = std::make_shared<FlattenOptions>();
  cmd->add_option("input", o->input, "A deep OpenEXR file")->required();
  cmd->add_option("output", o->output, "The flat image (.png or .exr)")->required();
  cmd->add_option("--background", o->background, "Background colour r,g,b,a (default 0,0,0,0)");
  return [o] { return runFlatten(*o); };
}

}  // namespace deepimage::cli
