#pragma once
// The viewer's Dear ImGui panel: the settings a frame runs with, the last frame's stage times
// (a rolling graph and a table, named as `render --stats` names them), memory by part,
// fragments, peak depth complexity, and the save buttons.
#include <deque>
#include <string>

#include "CameraRig.h"
#include "FrameWorker.h"
#include "ViewerSettings.h"

namespace deepimage::viewer {

// What the panel asks the viewer to do this time round.
struct PanelActions {
  bool saveImagePng = false;
  bool saveImageExr = false;
  bool saveDeep = false;  // from the next capture: <base>-deep.exr
  bool saveView = false;
  bool resetCamera = false;
};

struct PanelState {
  ViewerSettings settings;                  // edited in place; a change starts a new frame
  bool continuous = false;                  // render frame after frame, not only on a change
  std::string saveBase = "deepimage-view";  // the save buttons write <base>.png, ...
  std::string message;                      // the last save, or why it failed
  std::deque<float> captureMs, resolveMs;   // the rolling graph
  double shownFps = 0.0;
};

void recordFrame(PanelState& panel, const FrameResult& result);

PanelActions drawPanel(PanelState& panel, CameraRig& rig, const FrameResult* last,
                       const FrameWorker& worker, const std::string& title);

}  // namespace deepimage::viewer
