// The GL backend's shader permutations: each program is its stage files plus the defines
// that specialise it (layout, pass, sort, MAX_FRAGS, ...), whose values GlShared.h ties to the
// C++ enums.
#include <bit>

#include "gl/GlRendererImpl.h"
#include "gl/RegisterSortGenerator.h"
#include "raster/TriangleSetup.h"

namespace deepimage {
namespace {

using gl::ProgramDesc;
using gl::ShaderDefines;

// SORT's value; throws Error for the CPU-only sorts.
int sortDefine(SortKind s) {
  switch (s) {
    case SortKind::Insertion:
    case SortKind::InsertionMerge:
    case SortKind::RegisterBlockLocal:
    case SortKind::RegisterBlockGlobal: return int(s);
    case SortKind::Std: break;
    case SortKind::Vq: throw Error("the GL backend has no BASE-VQ technique (vqsort is CPU only)");
  }
  throw Error("the GL backend has no REFERENCE technique (std::sort is CPU only)");
}

}  // namespace

gl::ShaderLibrary GlRenderer::Impl::makeLibrary() {
  gl::ShaderLibrary lib;
  lib.set(gl::kRegisterSortFile, gl::generateRegisterSort());
  return lib;
}

ShaderDefines GlRenderer::Impl::lfbDefines(LfbLayout layout, const LfbOptions& o) {
  ShaderDefines d{{"LFB_LAYOUT", std::to_string(int(layout))}};
  if (layout == LfbLayout::BruteForce)
    d.push_back({"BF_LAYERS", std::to_string(o.bruteForceLayers)});
  if (layout == LfbLayout::LinkedPages) d.push_back({"PAGE_SIZE", std::to_string(o.pageSize)});
  return d;
}

GLuint GlRenderer::Impl::captureProgram(LfbLayout layout, const LfbOptions& o, Shading shading,
                                        int pass, bool exact, bool geometry) {
  ProgramDesc p{"capture.vert", "capture.frag", "", lfbDefines(layout, o)};
  if (exact) p.geometry = "capture.geom";
  p.defines.push_back({"EXACT_RASTER", exact ? "1" : "0"});
  // The CPU rasterizer's sub-pixel grid, which the exact capture snaps to as it does.
  p.defines.push_back({"SUBPIXEL", std::to_string(raster::kSubPixel)});
  p.defines.push_back({"LFB_PASS", std::to_string(pass)});
  p.defines.push_back({"SHADING", std::to_string(int(shading))});
  // The pass that stores fragments stores their normals too; a count pass has none to keep.
  if (geometry && pass == 1) p.defines.push_back({"LFB_GEOMETRY", "1"});
  return programs.get(p);
}

GLuint GlRenderer::Impl::resolveProgram(LfbLayout layout, const LfbOptions& o,
                                        const ResolveOptions& r, uint32_t maxFrags,
                                        GlResolveStage stage, bool list) {
  ProgramDesc p;
  if (stage == GlResolveStage::Compute)
    p.compute = "resolve.comp";
  else
    p.vertex = "fullscreen.vert", p.fragment = "resolve.frag";
  p.defines = lfbDefines(layout, o);
  if (stage == GlResolveStage::Compute) p.defines.push_back({"BMA_LIST", list ? "1" : "0"});
  p.defines.push_back({"SORT", std::to_string(sortDefine(r.technique.sort))});
  p.defines.push_back({"MAX_FRAGS", std::to_string(maxFrags)});
  p.defines.push_back(
      {"RS_BLOCK", std::to_string(std::min<uint32_t>(32, std::bit_ceil(maxFrags)))});
  p.defines.push_back({"COMPOSITE", std::to_string(int(r.op))});
  p.defines.push_back({"PRESORT", r.technique.presort ? "1" : "0"});
  return programs.get(p);
}

GLuint GlRenderer::Impl::maskProgram(LfbLayout layout, const LfbOptions& o) {
  return programs.get({"fullscreen.vert", "bma_mask.frag", "", lfbDefines(layout, o)});
}

GLuint GlRenderer::Impl::computeProgram(const std::string& file, ShaderDefines defines) {
  return programs.get({"", "", file, std::move(defines)});
}

}  // namespace deepimage
