// deepimage merge: the layers of one shot (deep OpenEXR files) as one deep file: every input's
// samples over the union of their data windows, each pixel made tidy by OpenEXR's rules. Work
// is in float from the samples as the files have them; colour is written half when every input's
// is (production files carry half HDR colour), float when asked or when any input is float.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "CommandSupport.h"
#include "Commands.h"
#include "Progress.h"
#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"

namespace deepimage::cli {
namespace {

struct MergeOptions {
  std::vector<std::string> inputs;
  std::string output;
  std::string maxMemory;
  bool forceFloat = false;
  bool quiet = false;
};

int runMerge(const MergeOptions& o) {
  namespace fs = std::filesystem;
  if (fs::path(o.output).extension() != ".exr")
    throw FileError(o.output, "merge writes a deep OpenEXR file: the output must end in .exr");
  checkOutputs({{"-o", o.output, ".exr"}}, o.inputs);
  // Inputs may take half the budget; the merged image takes about as much again.
  const uint64_t budget = o.maxMemory.empty() ? defaultDeepReadBudget() : parseBytes(o.maxMemory);
  uint64_t used = 0;
  Progress progress(!o.quiet);
  std::vector<DeepSamples> layers;
  for (const std::string& in : o.inputs) {
    progress.stage("reading " + in);
    DeepReadOptions read;
    read.maxMemoryBytes = std::max<uint64_t>(1, budget / 2 - std::min(budget / 2, used));
    read.progress = [&progress](double f) { progress.fraction(f); };
    DeepReadReport report;
    layers.push_back(readDeepExrSamples(in, &report, read));
    used += layers.back().offsets.size() * sizeof(uint64_t) +
            layers.back().samples.size() * sizeof(DeepSample);
    for (const std::string& note : report.notes)
      std::fprintf(stderr, "deepimage: note: %s: %s\n", in.c_str(), note.c_str());
  }
  progress.stage("merging");
  const DeepSamples merged = mergeDeep(layers);
  layers.clear();
  progress.stage("writing " + o.output);
  const bool half = merged.halfColour && !o.forceFloat;
  writeDeepExr(o.output, merged, DeepExrOptions{half});
  progress.done();
  std::printf("wrote %s (data window %s, display window %s, %llu samples, %s colour)\n",
              o.output.c_str(), describe(merged.dataWindow).c_str(),
              describe(merged.displayWindow).c_str(),
              static_cast<unsigned long long>(merged.samples.size()), half ? "half" : "float");
  return 0;
}

}  // namespace

CommandRun addMergeCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("merge", "Merge deep OpenEXR files into one tidy deep file");
  auto o = std::make_shared<MergeOptions>();
  cmd->add_option("inputs", o->inputs, "Deep OpenEXR files (scanline or tiled)")->required();
  cmd->add_option("-o,--output", o->output, "The merged deep OpenEXR file")->required();
  cmd->add_flag("--float", o->forceFloat,
                "Write R, G, B, A as float (default: half when every input's colour is half)");
  cmd->add_option("--max-memory", o->maxMemory,
                  "Memory the inputs and the merge may take, e.g. 8G (default: 3/4 of this "
                  "machine's)");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress line");
  return [o] { return runMerge(*o); };
}

}  // namespace deepimage::cli
