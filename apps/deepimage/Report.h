#pragma once
// Plain-text and JSON summaries the commands print: stages, triangles, depth complexity, memory.
#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include "deepimage/DeepImage.h"
#include "deepimage/Lfb.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Technique.h"

namespace deepimage::cli {

class StageTable {
 public:
  void add(std::string stage, double ms) { mRows.push_back({std::move(stage), ms}); }
  // Runs fn and records the time it took as stage.
  template <class Fn>
  void timed(std::string stage, Fn&& fn) {
    const auto start = std::chrono::steady_clock::now();
    fn();
    add(std::move(stage),
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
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
// What ran, for --stats-json: the backend ("cpu" or "gl"), the technique, and on the GL
// backend its device and resolve stage (the CPU backend records its thread count instead).
struct RunLabels {
  std::string backend = "cpu";
  std::string technique;
  std::string device;
  std::string glResolve;
};
void writeStatsJson(const std::string& path, const std::string& scene, const std::string& view,
                    const RasterOptions& raster, const LfbStats& lfb, const DepthComplexity& dc,
                    const StageTable& stages, const RunLabels& labels);
// Writes text (a JSON dump, a Markdown table) to path atomically; throws FileError.
void writeTextFile(const std::string& path, const std::string& text);
int threadCount(int requested);
// 1234567 -> "1,234,567"
std::string withCommas(uint64_t n);

}  // namespace deepimage::cli
