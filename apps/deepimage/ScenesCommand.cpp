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
                                 "List the built-in scenes with their views and "
                                 "triangle counts");
  auto names = std::make_shared<bool>(false);
  cmd->add_flag("--names", *names, "Print only the names, without building the scenes");
  return [names] {
    const DataPaths data = DataPaths::fromEnvironment();
    if (*names) {
      for (const SceneInfo& info : sceneLibrary()) std::printf("%s\n", info.name.c_str());
      return 0;
    }
    std::printf("%-11s %12s  %-22s %s\n", "scene", "triangles", "views", "description");
    Progress progress(true);
    for (const SceneInfo& info : sceneLibrary()) {
      progress.stage("building " + info.name);
      std::string views;
      for (const std::string& v : info.views) views += (views.empty() ? "" : " ") + v;
      std::string triangles;
      try {
        triangles = withCommas(makeLibraryScene(info.name, data).triangleCount());
      } catch (const FileError& e) {
        triangles = "no data";
        views += " (" + e.path() + " missing)";
      }
      std::printf("%-11s %12s  %-22s %s\n", info.name.c_str(), triangles.c_str(), views.c_str(),
                  info.description.c_str());
      std::fflush(stdout);
    }
    return 0;
  };
}

}  // namespace deepimage::cli
