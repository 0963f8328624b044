#pragma once
// A viewer script (docs/VIEWER.md): camera keyframes, setting changes and screenshots at given
// frames, so that tests and recordings run the interactive code without a person.
//
//   {"keyframes": [
//     {"frame": 0, "view": "front", "set": {"technique": "BASE-IS", "lfb": "linked-lists"},
//      "screenshot": "a.png"},
//     {"frame": 4, "camera": {"eye": [0, 1, 6], "target": [0, 0, 0], "fov": 45},
//      "screenshot": "b.exr", "window_screenshot": "panel.png"}]}
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "CameraRig.h"
#include "deepimage/Scene.h"

namespace deepimage::viewer {

struct ScriptKeyframe {
  int frame = 0;
  std::optional<Camera> camera;                          // a view's camera, or one the script gives
  std::vector<std::pair<std::string, std::string>> set;  // setting, value (setSetting's)
  std::string screenshot;        // the frame's image (.png or .exr), as `render -o` writes it
  std::string windowScreenshot;  // the window as shown, the panel included (.png)
  std::string deepOut;           // the frame's deep image, as `render --deep-out` writes it
  std::string saveView;          // the camera as a scene file's view (JSON)
  std::optional<glm::ivec2> windowSize;  // resize the window first: the frame follows it
};

struct ViewerScript {
  std::vector<ScriptKeyframe> keyframes;  // by frame, strictly increasing
  int frames = 0;                         // how many the script runs: its last keyframe + 1

  // The camera at frame: keyframed cameras interpolated, `start` before the first.
  Camera cameraAt(int frame, const Camera& start) const;
  // Every file the script writes, for the output checks before any work.
  std::vector<std::string> outputs() const;
};

// Reads and checks a script against the scene's views (a camera key may start from a view and
// change some of it). Throws FileError/Error naming the file and the problem.
ViewerScript readViewerScript(const std::filesystem::path& path, const Scene& scene,
                              const Camera& start);

}  // namespace deepimage::viewer
