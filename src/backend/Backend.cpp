#include "deepimage/Backend.h"

#include <tbb/info.h>

#include <cmath>

#include "backend/Backends.h"
#include "deepimage/Error.h"

namespace deepimage {

void checkImageSize(int width, int height) {
  if (width < 1 || height < 1 || width > kMaxImageSide || height > kMaxImageSide)
    throw Error("image size " + std::to_string(width) + "x" + std::to_string(height) +
                " is out of range (1 to " + std::to_string(kMaxImageSide) + " per side)");
}

void checkEarlyExit(const ResolveOptions& resolve) {
  const float v = resolve.earlyExitVisibility;
  if (!std::isfinite(v) || v < 0.0f || v >= 1.0f)
    throw Error("early-exit visibility must be a number in [0, 1)");
  if (v > 0.0f && resolve.op == CompositeOperator::Over)
    throw Error("early exit needs front-to-back compositing (under); over runs back to front");
}

int workerThreadCount(int requested) {
  return requested > 0 ? requested : tbb::info::default_concurrency();
}

void Backend::check(const FrameOptions& options) const {
  backendInfo(kind()).check(options);
}

std::string Backend::stageLabel(const FrameStage& s) const {
  switch (s.phase) {
    case StagePhase::Capture: return "capture: " + s.name;
    case StagePhase::Resolve: return "resolve: " + s.name;
    default: return s.name;
  }
}

namespace backend {

void appendStages(std::vector<FrameStage>& out, StagePhase phase,
                  const std::vector<StageTime>& stages) {
  for (const StageTime& s : stages) out.push_back({phase, s.stage, s.ms});
}

}  // namespace backend
}  // namespace deepimage
