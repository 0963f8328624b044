#include "LfbOptionsCli.h"

#include "CommandSupport.h"

namespace deepimage::cli {

void LfbOptionsCli_unused();

void LfbCliOptions::add(CLI::App& cmd) {
  cmd.add_option("--lfb", layout,
                 "LFB layout: brute-force, linked-lists, linked-pages, linearized (default), "
                 "coalesced (or bf, ll, lp, l, cl)");
  cmd.add_option("--layers", layers, "Brute force: layers per pixel (default 32)")
      ->check(CLI::Range(1, 4096));
  cmd.add_option("--page-size", pageSize, "Linked pages: fragments per page (default 4)")
      ->check(CLI::Range(1, 64));
  cmd.add_option("--predict", predicted,
                 "Linked lists/pages: fragments to allocate up front (default 8 per pixel); "
                 "a short prediction grows and renders again");
  cmd.add_option("--max-memory", maxMemory,
                 "Refuse to allocate an LFB larger than this, e.g. 512M or 2G");
}

LfbOptions LfbCliOptions::options() const {
  LfbOptions o;
  o.bruteForceLayers = layers;
  o.pageSize = pageSize;
  o.predictedFragments = predicted;
  o.maxMemoryBytes = maxMemory.empty() ? 0 : parseBytes(maxMemory);
  return o;
}

}  // namespace deepimage::cli
