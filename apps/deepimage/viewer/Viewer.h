#pragma once
// `deepimage view`'s window: GLFW with an OpenGL 4.5 core context, the frames from a
// FrameWorker shown through a texture, a Dear ImGui panel, and scripted runs (ViewerScript).
// Built only when GLFW and Dear ImGui are found (DEEPIMAGE_HAVE_VIEWER).
#include <optional>
#include <string>

#include "ViewerScript.h"
#include "ViewerSettings.h"
#include "deepimage/Scene.h"

namespace deepimage::viewer {

struct ViewerLaunch {
  const Scene* scene = nullptr;
  View start;  // the named view the cameras start at
  ViewerSettings settings;
  int width = 960;  // the window's starting size; frames follow its framebuffer
  int height = 540;
  std::optional<ViewerScript> script;
  int frames = 0;     // frames to show (0: until the window closes; a script: its own count)
  bool exit = false;  // close after `frames` (or the script)
  bool panel = true;  // the ImGui panel (off: the frame alone, for timing the bare viewer)
};

// Throws Error (one line, for exit 2) when there is no display to open a window on.
void checkDisplay();

// Opens the window and runs until it closes (or the frames are done, with exit). Throws
// Error when there is no display or no OpenGL 4.5 context. Returns the exit code.
int runViewer(const ViewerLaunch& launch);

}  // namespace deepimage::viewer
