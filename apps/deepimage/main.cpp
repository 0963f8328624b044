// deepimage: exact order-independent transparency and deep images from the command line.
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>
#include <memory>

#include "CommandSupport.h"
#include "Commands.h"
#include "deepimage/Error.h"

int main(int argc, char** argv) {
  using namespace deepimage::cli;
  // Frame-sized temporaries (tables, images, set-up buffers) come and go every frame; keep
  // freed memory in the heap instead of returning it to the kernel, so the next frame does not
  // pay a page fault for every 4 KiB again (expensive on virtual machines).
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  CLI::App app{"deepimage: deep image rendering and exact order-independent transparency"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "deepimage 0.1.0");
  std::map<CLI::App*, CommandRun> commands;
  auto add = [&](CommandRun (*addCommand)(CLI::App&)) {
    const size_t before = app.get_subcommands({}).size();
    CommandRun run = addCommand(app);
    commands[app.get_subcommands({})[before]] = std::move(run);
  };
  add(addRenderCommand);
  add(addScenesCommand);
  add(addStatsCommand);
  add(addBenchCommand);
  add(addInfoCommand);
  add(addFlattenCommand);
  add(addCacheCommand);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }
  try {
    for (auto& [sub, run] : commands)
      if (sub->parsed()) return run();
  } catch (const deepimage::Error& e) {
    std::fprintf(stderr, "deepimage: error: %s\n", e.what());
    return kExitUsage;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "deepimage: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "deepimage: internal error: %s\n", e.what());
    return 1;
  }
  return 1;
}
