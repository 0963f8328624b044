#pragma once
// Stage times of a GL frame behind one interface, in two variants. Timer queries: pairs of
// GL_TIMESTAMP queries (GPU time between a stage's first and last command), read at the end of
// the frame so the GPU never waits on the CPU mid-frame. glFinish: the CPU clock between two
// glFinish calls, for software renderers (llvmpipe) that defer draws to a flush yet stamp
// queries as they are submitted. Work done on the CPU (allocation, read-back) is timed there.
#include <memory>
#include <string>
#include <vector>

#include "deepimage/Lfb.h"

namespace deepimage::gl {

class StageTimer {
 public:
  virtual ~StageTimer() = default;
  // Starts a stage that end() closes, appended to `out` (stages do not nest).
  virtual void begin(std::vector<StageTime>& out, std::string name) = 0;
  virtual void end() = 0;
  // Writes the times of the stages begun since the last call (waits for the GPU if needed).
  virtual void resolve() = 0;
};

enum class StageTiming { TimerQueries, Finish };

std::unique_ptr<StageTimer> makeStageTimer(StageTiming timing);
// The variant that measures this GL renderer (GL_RENDERER string) truthfully.
StageTiming stageTimingFor(const std::string& renderer);

}  // namespace deepimage::gl
