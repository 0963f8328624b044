// deepimage: exact order-independent transparency and deep images from the command line.
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <map>
#include <memory>

#include "CommandSupport.h"
#include "Commands.h"
#include "deepimage/AtomicFile.h"
#include "deepimage/Error.h"
#include "deepimage/SceneLoader.h"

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
  bool allowOutside = false;
  app.add_flag("--allow-outside-paths", allowOutside,
               "Let scene files name files outside their own folder (also "
               "DEEPIMAGE_ALLOW_OUTSIDE_PATHS=1); refused by default");
  // Options of the app are accepted after the command too (`render --allow-outside-paths`);
  // commands take this setting when they are added, so it comes first.
  app.fallthrough();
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
  add(addMergeCommand);
  add(addCompareCommand);
  add(addCacheCommand);
  add(addDofCommand);

  // An interrupted write leaves no temporary file behind.
  deepimage::io::removeTempFilesOnSignal();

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
  if (allowOutside) deepimage::setAllowOutsidePaths(true);
  // Messages quote files and arguments: whatever got through unescaped is escaped here, and no
  // message runs to pages.
  const auto say = [](const char* kind, const char* what) {
    std::fprintf(stderr, "deepimage: %s: %s\n", kind, deepimage::printable(what, 4096).c_str());
  };
  try {
    for (auto& [sub, run] : commands)
      if (sub->parsed()) return run();
  } catch (const deepimage::Error& e) {
    say("error", e.what());
    return kExitUsage;
  } catch (const std::bad_alloc&) {
    // Running out of memory is the size of the work the user asked for: a budget they can set.
    say("error",
        "out of memory; a smaller --size, or --max-memory (render, bench) to be told what the "
        "LFB would need, fits the machine");
    return kExitUsage;
  } catch (const std::exception& e) {
    say("internal error", e.what());
    return 1;
  }
  return 1;
}
