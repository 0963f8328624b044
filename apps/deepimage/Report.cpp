#include "Report.h"

#include <cerrno>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "deepimage/AtomicFile.h"
#include "deepimage/DepthComplexity.h"
#include "deepimage/Error.h"

namespace deepimage::cli {

std::string withCommas(uint64_t n) {
  std::string digits = std::to_string(n);
  for (int i = int(digits.size()) - 3; i > 0; i -= 3) digits.insert(size_t(i), ",");
  return digits;
}

void StageTable::print() const {
  std::printf("%-36s %10s\n", "stage", "ms");
  for (const StageTime& row : mRows) std::printf("%-36s %10.1f\n", row.stage.c_str(), row.ms);
}

void printTriangles(const RasterStats& s) {
  std::printf("triangles: %s submitted, %s rasterized, %s clipped, %s rejected\n",
              withCommas(s.trianglesSubmitted).c_str(), withCommas(s.trianglesRasterized).c_str(),
              withCommas(s.trianglesClipped).c_str(), withCommas(s.trianglesRejected).c_str());
}

void printDepthComplexity(const DepthComplexity& dc) {
  std::printf("fragments: %s total, peak %u per pixel, mean %.2f over %s covered pixels\n",
              withCommas(dc.totalFragments).c_str(), dc.peak, dc.meanOverCovered,
              withCommas(dc.coveredPixels).c_str());
  // An empty image is almost always a wrong view or a broken file, not the intent.
  if (dc.totalFragments == 0)
    std::fprintf(stderr,
                 "deepimage: warning: no fragments: the view sees none of the scene's triangles "
                 "(check --view, the scene's views and its scale)\n");
}

void printLfbNotes(const LfbStats& s) {
  if (s.rerenders)
    std::printf(
        "note: the predicted allocation was short; grew to %s fragments and rendered "
        "%u more time%s\n",
        withCommas(s.allocatedFragments).c_str(), s.rerenders, s.rerenders == 1 ? "" : "s");
  if (s.droppedFragments)
    std::printf(
        "warning: brute force kept the nearest fragments and dropped %s fragments in %s "
        "pixels (raise --layers)\n",
        withCommas(s.droppedFragments).c_str(), withCommas(s.droppedPixels).c_str());
}

void printResolveNotes(const ResolveStats& s, const Technique& technique) {
  if (technique.presort && s.sortedPixels)
    std::printf("presort: templates sorted %s of %s pixels (%.1f%%)\n",
                withCommas(s.presortedPixels).c_str(), withCommas(s.sortedPixels).c_str(),
                100.0 * double(s.presortedPixels) / double(s.sortedPixels));
  if (s.droppedFragments)
    std::printf(
        "warning: MAX_FRAGS %u kept the nearest fragments and dropped %s fragments in "
        "%s pixels\n",
        s.maxFrags, withCommas(s.droppedFragments).c_str(), withCommas(s.droppedPixels).c_str());
}

DepthComplexity lfbDepthComplexity(const Lfb& lfb) {
  return summarizeDepthComplexity(pixelCounts(lfb));
}

void printMemory(const std::vector<MemoryPart>& memory) {
  uint64_t total = 0;
  std::printf("%-36s %12s\n", "memory", "MiB");
  for (const MemoryPart& m : memory) {
    std::printf("%-36s %12.2f\n", m.part.c_str(), double(m.bytes) / double(1 << 20));
    total += m.bytes;
  }
  std::printf("%-36s %12.2f\n", "total", double(total) / double(1 << 20));
}

namespace {

// EmbreeRenderer.h's toString is in deepimage::embree, which a build without Embree lacks.
const char* bvhQualityName(EmbreeBuildQuality quality) {
  return quality == EmbreeBuildQuality::Low    ? "low"
         : quality == EmbreeBuildQuality::High ? "high"
                                               : "medium";
}

}  // namespace

void printFrameReport(const BackendInfo& info, const FrameOptions& options, const Frame& frame,
                      const StageTable& stages, const Backend& backend, bool memory) {
  if (frame.embree)
    std::printf("triangles: %s in the BVH\n", withCommas(frame.embree->triangles).c_str());
  else
    printTriangles(frame.lfb.raster);
  printDepthComplexity(summarizeDepthComplexity(frame.counts));
  if (info.usesLfb) {
    printLfbNotes(frame.lfb);
    printResolveNotes(frame.resolve, options.resolve.technique);
  }
  stages.print();
  const std::string note = backend.timingNote(frame);
  if (!note.empty()) std::printf("%s\n", note.c_str());
  if (!memory) return;
  if (!frame.embree) printMemory(frame.lfb.memory);
  // Shading per fragment, thread time, so the rasterizer and the peer compare in one run.
  if (const RasterStats& rs = frame.lfb.raster; !frame.embree && rs.shadedFragments)
    std::printf("shading: %s fragments, %.2f ns per fragment (thread time; SIMD span shader)\n",
                withCommas(rs.shadedFragments).c_str(),
                rs.shadeThreadMs * 1e6 / double(rs.shadedFragments));
  if (const auto& s = frame.embree) {
    const double ns = s->shadedHits ? s->shadeMs * s->workers * 1e6 / double(s->shadedHits) : 0.0;
    const double cpuNs = s->shadedHits ? s->shadeCpuMs * 1e6 / double(s->shadedHits) : 0.0;
    std::printf("shading: %s hits, %.2f ns per hit (thread time; %.2f ns of CPU time)\n",
                withCommas(s->shadedHits).c_str(), ns, cpuNs);
    std::printf(
        "static scene (BVH built once, apart): %.1f ms a frame; dynamic (BVH built every "
        "frame): %.1f ms\n",
        s->renderMs, s->renderMs + s->buildMs);
  }
}

void writeFrameJson(const std::string& path, const BackendInfo& info, const Backend& backend,
                    const std::string& scene, const std::string& view, const FrameOptions& options,
                    const Frame& frame, const StageTable& stages) {
  const DepthComplexity dc = summarizeDepthComplexity(frame.counts);
  nlohmann::json j;
  j["scene"] = scene;
  j["view"] = view;
  if (frame.embree) {
    // The peer has no LFB and no technique: its own fields.
    j["backend"] = info.name;
    j["width"] = options.width;
    j["height"] = options.height;
    j["threads"] = threadCount(options.threads);
    j["build_quality"] = bvhQualityName(options.bvhQuality);
  } else {
    j["width"] = options.width;
    j["height"] = options.height;
    j["backend"] = info.name;
    j["technique"] = techniqueName(options);
    if (info.kind == BackendKind::Gl) {
      j["device"] = backend.device();
      j["gl_resolve"] = toString(options.glResolve);
    } else {
      j["threads"] = threadCount(options.threads);
    }
    j["lfb"] = toString(frame.lfb.layout);
  }
  j["fragments"] = dc.totalFragments;
  j["peak_depth_complexity"] = dc.peak;
  j["mean_depth_complexity"] = dc.meanOverCovered;
  j["covered_pixels"] = dc.coveredPixels;
  if (frame.embree) {
    j["triangles"] = frame.embree->triangles;
    j["render_wall_ms"] = frame.embree->renderMs;
    j["build_ms"] = frame.embree->buildMs;
    j["shaded_hits"] = frame.embree->shadedHits;
    j["shade_thread_ms"] = frame.embree->shadeMs * frame.embree->workers;
  } else {
    const LfbStats& lfb = frame.lfb;
    j["triangles"] = lfb.raster.trianglesSubmitted;
    j["rerenders"] = lfb.rerenders;
    j["dropped_fragments"] = lfb.droppedFragments;
    j["dropped_pixels"] = lfb.droppedPixels;
    j["allocated_fragments"] = lfb.allocatedFragments;
    for (const StageTime& s : lfb.stages) j["lfb_stages_ms"][s.stage] = s.ms;
  }
  for (const StageTime& s : stages.rows())
    j["stages_ms"].push_back({{"stage", s.stage}, {"ms", s.ms}});
  if (!frame.embree) {
    for (const MemoryPart& m : frame.lfb.memory) j["memory_bytes"][m.part] = m.bytes;
    j["memory_total_bytes"] = frame.lfb.memoryBytes();
  }
  writeTextFile(path, j.dump(2) + "\n");
}

void writeTextFile(const std::string& path, const std::string& text) {
  io::writeAtomically(path, [&](const std::filesystem::path& temp) {
    std::ofstream out(temp);
    errno = 0;
    out << text;
    out.flush();
    if (!out) throw FileError(path, "cannot write: " + io::systemReason("write failed"));
  });
}

int threadCount(int requested) {
  return workerThreadCount(requested);
}

}  // namespace deepimage::cli
