#pragma once
// What the viewer's panel and scripts change between frames, and the FrameOptions a frame of
// them asks the backend for: the same options `deepimage render` takes, by the same names.
#include <string>
#include <vector>

#include "deepimage/Backend.h"

namespace deepimage::viewer {

struct ViewerSettings {
  BackendKind backend = BackendKind::Cpu;
  std::string layout = "linearized";  // toString(LfbLayout)
  std::string technique = "BMA-RBS-L";
  bool presort = false;
  uint32_t maxFrags = 0;  // 0: keep every fragment
  std::string shading = "lit";
  std::string composite = "over";
  int threads = 0;  // CPU workers, 0: every hardware thread
  // The depth-complexity false colour (stats --dc-image's ramp) instead of the image; scale 0
  // is the frame's peak.
  bool overlay = false;
  uint32_t overlayScale = 0;

  bool operator==(const ViewerSettings&) const = default;
};

// The names the panel offers, in `render --help` order.
const std::vector<std::string>& layoutNames();
const std::vector<std::string>& techniqueNames();
const std::vector<std::string>& shadingNames();
const std::vector<std::string>& compositeNames();

// A frame of these settings at width x height; throws Error naming a bad value (an unknown
// technique, an option the backend cannot run: its registry line's check).
FrameOptions frameOptions(const ViewerSettings& s, int width, int height);

// Sets one setting from its script name ("technique", "lfb", "presort", "max_frags",
// "shading", "composite", "backend", "threads", "overlay", "overlay_scale") and a value as
// text; throws Error naming the key and what it takes.
void setSetting(ViewerSettings& s, const std::string& key, const std::string& value);

}  // namespace deepimage::viewer
