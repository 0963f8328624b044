#pragma once
// Each command registers its options on a subcommand and returns what to run once parsed.
#include <CLI/CLI.hpp>
#include <functional>

namespace deepimage::cli {

using CommandRun = std::function<int()>;

CommandRun addRenderCommand(CLI::App& app);
CommandRun addScenesCommand(CLI::App& app);
CommandRun addStatsCommand(CLI::App& app);
CommandRun addBenchCommand(CLI::App& app);
CommandRun addInfoCommand(CLI::App& app);
CommandRun addFlattenCommand(CLI::App& app);
CommandRun addMergeCommand(CLI::App& app);
CommandRun addCompareCommand(CLI::App& app);
CommandRun addCacheCommand(CLI::App& app);
CommandRun addDofCommand(CLI::App& app);

}  // namespace deepimage::cli
