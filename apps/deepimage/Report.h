#pragma once
// Plain-text and JSON summaries the commands print: stages, triangles, depth complexity, memory.
#include <string>
#include <utility>
#include <vector>

#include "deepimage/Backend.h"
#include "deepimage/DeepImage.h"
#include "deepimage/Lfb.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Technique.h"
#include "util/Timing.h"

namespace deepimage::cli {

class StageTable {
 public:
  void add(std::string stage, double ms) { mRows.push_back({std::move(stage), ms}); }
  void add(const Backend& backend, const FrameStage& stage) {
    add(backend.stageLabel(stage), stage.ms);
  }
  // Runs fn and records the time it took as stage.
  template <class Fn>
  void timed(std::string stage, Fn&& fn) {
    add(std::move(stage), util::timeMs(fn));
  }
  void print() const;
  const std::vector<StageTime>& rows() const { return mRows; }

 private:
  std::vector<StageTime> mRows;
};

void printTriangles(const RasterStats& stats);
void printDepthComplexity(const DepthComplexity& dc);
void printLfbNotes(const LfbStats& stats);  // re-renders, dropped fragments
void printResolveNotes(const ResolveStats& stats, const Technique& technique);
DepthComplexity lfbDepthComplexity(const Lfb& lfb);
void printMemory(const std::vector<MemoryPart>& memory);
// What render prints under its first line: triangles, depth complexity, the LFB's and the
// resolve's notes, the stages and how they were timed, and with `memory` the LFB's parts.
void printFrameReport(const BackendInfo& info, const FrameOptions& options, const Frame& frame,
                      const StageTable& stages, const Backend& backend, bool memory);
// --stats-json: what ran, the counts, the stages and (LFB backends) the memory.
void writeFrameJson(const std::string& path, const BackendInfo& info, const Backend& backend,
                    const std::string& scene, const std::string& view, const FrameOptions& options,
                    const Frame& frame, const StageTable& stages);
// Writes text (a JSON dump, a Markdown table) to path atomically; throws FileError.
void writeTextFile(const std::string& path, const std::string& text);
int threadCount(int requested);
// 1234567 -> "1,234,567"
std::string withCommas(uint64_t n);

}  // namespace deepimage::cli
