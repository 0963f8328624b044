#pragma once
// The LFB options that render, stats and bench share on the command line.
#include <CLI/CLI.hpp>
#include <memory>
#include <string>

#include "deepimage/Lfb.h"

namespace deepimage::cli {

struct LfbCliOptions {
  std::string layout = "linearized";
  uint32_t layers = 32;
  uint32_t pageSize = 4;
  uint64_t predicted = 0;
  std::string maxMemory;

  void add(CLI::App& cmd);
  LfbLayout parsedLayout() const { return parseLfbLayout(layout); }
  LfbOptions options() const;
};

}  // namespace deepimage::cli
