#pragma once
// What the CLI's commands share: finding a scene by name or file, parsing sizes, reporting.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "deepimage/DataPaths.h"
#include "deepimage/Error.h"
#include "deepimage/Scene.h"

namespace deepimage::cli {

// Exit codes: 0 success, 1 an internal error, 2 bad arguments or bad input files.
inline constexpr int kExitUsage = 2;

struct Size {
  int width = 0;
  int height = 0;
};

// "WxH" with both sides in 1..16384; throws Error otherwise.
Size parseSize(const std::string& text);
// "a,b,c..." as exactly n finite numbers, each in [lo, hi]; throws `bad` otherwise.
std::vector<float> parseNumberList(const std::string& text, size_t n, float lo, float hi,
                                   const Error& bad);

// "512M", "2G", "1.5GiB", "4096" (bytes); binary units. Throws Error otherwise, also for less
// than one byte and for infinite or absurd sizes (which would otherwise read as "no budget").
uint64_t parseBytes(const std::string& text);

// One output of a command: its option (for messages), its path, and the extension its format
// fixes ("" when the format follows the extension, as for images).
struct OutputFile {
  const char* option;
  std::string path;
  std::string extension;
};

// Before any work: every output passes the output-path policy (io::checkOutputPath), no two
// name the same file, and none is one of the inputs. Empty paths are skipped. Throws Error.
void checkOutputs(const std::vector<OutputFile>& outputs,
                  const std::vector<std::string>& inputs = {});

// A library scene by name, else a scene file (OBJ, PLY, glTF, JSON). Throws Error/FileError.
Scene loadScene(const std::string& nameOrPath, const DataPaths& data);

// The named view, the scene's first view when name is empty; throws Error listing the views.
const View& findView(const Scene& scene, const std::string& name);

// --backend NAME, its help and its choices from the backend registry (include/deepimage/
// Backend.h); `only` limits the choices (empty: every backend).
void addBackendOption(CLI::App& cmd, std::string& backend, std::vector<std::string> only = {});

}  // namespace deepimage::cli
