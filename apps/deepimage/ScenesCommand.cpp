#include <cstdio>

#include "CommandSupport.h"
#include "Commands.h"
#include "Progress.h"
#include "Report.h"
#include "deepimage/Error.h"
#include "deepimage/SceneLibrary.h"

namespace deepimage::cli {

CommandRun addScenesCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("scenes",
                                 "List the built-in scenes with their views (instantly: nothing "
                                 "is built unless --triangles asks for counts)");
  auto names = std::make_shared<bool>(false);
  auto triangles = std::make_shared<bool>(false);
  cmd->add_flag("--names", *names, "Print only the names");
  cmd->add_flag("--triangles", *triangles,
                "Build every scene to count its triangles (seconds: the atrium's textures)");
  return [names, triangles] {
    const DataPaths data = DataPaths::fromEnvironment();
    if (*names) {
      for (const SceneInfo& info : sceneLibrary()) std::printf("%s\n", info.name.c_str());
      return 0;
    }
    if (!*triangles) {
      std::printf("%-11s %-22s %s\n", "scene", "views", "description");
      for (const SceneInfo& info : sceneLibrary()) {
        std::string views;
        for (const std::string& v : info.views) views += (views.empty() ? "" : " ") + v;
        std::printf("%-11s %-22s %s%s\n", info.name.c_str(), views.c_str(),
                    info.description.c_str(), info.needsData ? " [data]" : "");
      }
      std::printf("[data]: reads meshes from %s\n",
                  data.data.empty() ? "DEEPIMAGE_DATA (not set)" : data.data.string().c_str());
      return 0;
    }
    std::printf("%-11s %12s  %-22s %s\n", "scene", "triangles", "views", "description");
    std::fflush(stdout);
    for (const SceneInfo& info : sceneLibrary()) {
      std::string views;
      for (const std::string& v : info.views) views += (views.empty() ? "" : " ") + v;
      std::string count;
      {
        // The progress line is cleared (its destructor) before the row is printed.
        Progress progress(true);
        progress.stage("building " + info.name);
        try {
          count = withCommas(makeLibraryScene(info.name, data).triangleCount());
        } catch (const FileError& e) {
          count = "no data";
          views += " (" + e.path() + " missing)";
        }
      }
      std::printf("%-11s %12s  %-22s %s\n", info.name.c_str(), count.c_str(), views.c_str(),
                  info.description.c_str());
      std::fflush(stdout);
    }
    return 0;
  };
}

}  // namespace deepimage::cli
