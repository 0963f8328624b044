#pragma once
// The backends behind include/deepimage/Backend.h, one file each; the registry creates them.
#include <memory>

#include "deepimage/Backend.h"

namespace deepimage::backend {

void checkCpuOptions(const FrameOptions& options);
void checkGlOptions(const FrameOptions& options);
void checkEmbreeOptions(const FrameOptions& options);

std::unique_ptr<Backend> makeCpuBackend();
std::unique_ptr<Backend> makeGlBackend();
std::unique_ptr<Backend> makeEmbreeBackend();

// Copies a library stage list (LfbStats::stages, ResolveStats::stages) into frame stages.
void appendStages(std::vector<FrameStage>& out, StagePhase phase,
                  const std::vector<StageTime>& stages);

}  // namespace deepimage::backend
