// deepimage info: what a deep OpenEXR file holds: size, samples, depth complexity, channels,
// state and compression, and anything the reader could not keep exactly.
#include <cstdio>
#include <memory>
#include <string>

#include "Commands.h"
#include "deepimage/DeepExr.h"

namespace deepimage::cli {
namespace {

int runInfo(const std::string& path) {
  DeepReadReport report;
  const DeepImage image = readDeepExr(path, &report);
  const DepthComplexity dc = image.depthComplexity();
  std::printf("%s: deep %s OpenEXR, %dx%d\n", path.c_str(), report.tiled ? "tiled" : "scanline",
              image.width(), image.height());
  std::printf("samples: %llu\n", static_cast<unsigned long long>(dc.totalFragments));
  std::printf("depth complexity: peak %u, mean %.2f over %llu covered pixels (%.2f over all)\n",
              dc.peak, dc.meanOverCovered, static_cast<unsigned long long>(dc.coveredPixels),
              image.pixelCount() ? double(dc.totalFragments) / double(image.pixelCount()) : 0.0);
  std::string channels;
  for (const std::string& c : report.channels) channels += (channels.empty() ? "" : ", ") + c;
  std::printf("channels: %s\n", channels.c_str());
  std::printf("deepImageState: %s\n", report.deepImageState.c_str());
  std::printf("compression: %s\n", report.compression.c_str());
  for (const std::string& note : report.notes) std::printf("note: %s\n", note.c_str());
  return 0;
}

}  // namespace

CommandRun addInfoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Describe a deep OpenEXR file");
  auto path = std::make_shared<std::string>();
  cmd->add_option("file", *path, "A deep OpenEXR file (scanline or tiled)")->required();
  return [path] { return runInfo(*path); };
}

}  // namespace deepimage::cli
