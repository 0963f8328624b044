#pragma once
// The report's plotting script (plot_bench.py), embedded at build time so an installed binary
// needs no source tree, and run with Debian's python3-matplotlib.
#include <filesystem>

namespace deepimage::cli {

// Runs python3 on the script with the report's JSON; throws Error if python3 or matplotlib is
// missing or the script fails.
void plotBenchReport(const std::filesystem::path& json, const std::filesystem::path& dir);

}  // namespace deepimage::cli
