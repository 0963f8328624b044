// The LFB's buffers on the GPU: what each layout allocates for a frame (within the memory
// budget), how a frame zeroes them, where they are bound, and the counts read back.
#include "gl/GlRendererImpl.h"
#include "lfb/LfbBase.h"
#include "lfb/TilesIndex.h"

namespace deepimage {

void GlRenderer::Impl::checkBudget(const LfbOptions& lo, const lfb::LayoutSizes& sizes,
                                   const std::string& what) {
  const uint64_t bytes = lfb::layoutBytes(sizes, lfb::MemorySide::Gpu);
  if (lo.maxMemoryBytes && bytes > lo.maxMemoryBytes)
    throw Error("the LFB needs " + lfb::formatBytes(bytes) + " for " + what +
                ", over the --max-memory budget of " + lfb::formatBytes(lo.maxMemoryBytes));
}

void GlRenderer::Impl::ensureTables(LfbLayout layout, const LfbOptions& lo, uint64_t pixels,
                                    uint64_t countSlots) {
  const uint64_t blocks = countSlots / lfb::kBlockPixels;
  counts.ensure((countSlots + 1) * 4);
  locks.ensure(layout == LfbLayout::BruteForce || layout == LfbLayout::LinkedPages ? pixels * 4
                                                                                   : 4);
  allocator.ensure(4);
  switch (layout) {
    case LfbLayout::BruteForce:
      checkBudget(
          lo, {.layout = layout, .pixels = pixels, .layers = lo.bruteForceLayers},
          std::to_string(lo.bruteForceLayers) + " layers of " + std::to_string(pixels) + " pixels");
      data.ensure(pixels * lo.bruteForceLayers * 8);
      offsets.ensure(4);
      next.ensure(4);
      break;
    case LfbLayout::LinkedLists:
      if (capacity >= gl::kNull)
        throw Error("linked-lists LFB: " + std::to_string(capacity) + " nodes do not fit 32 bits");
      checkBudget(lo, {.layout = layout, .pixels = pixels, .capacity = capacity},
                  std::to_string(capacity) + " nodes");
      data.ensure(capacity * 8);
      next.ensure(capacity * 4);
      offsets.ensure(pixels * 4);
      break;
    case LfbLayout::LinkedPages:
      if (capacity >= gl::kNull)
        throw Error("linked-pages LFB: " + std::to_string(capacity) + " pages do not fit 32 bits");
      checkBudget(
          lo, {.layout = layout, .pixels = pixels, .pageSize = lo.pageSize, .capacity = capacity},
          std::to_string(capacity) + " pages of " + std::to_string(lo.pageSize) + " fragments");
      data.ensure(capacity * lo.pageSize * 8);
      next.ensure(capacity * 4);
      offsets.ensure(pixels * 4);
      break;
    case LfbLayout::Linearized: offsets.ensure((pixels + 1) * 4); break;
    case LfbLayout::Coalesced:
      offsets.ensure((blocks + 1) * 4);
      blockMax.ensure((blocks + 1) * 4);
      break;
  }
  next.ensure(4);
  data.ensure(8);
}

void GlRenderer::Impl::zeroTables(LfbLayout layout, uint64_t pixels, uint64_t countSlots) {
  counts.fill(0, (countSlots + 1) * 4);
  if (layout == LfbLayout::LinkedLists || layout == LfbLayout::LinkedPages)
    offsets.fill(gl::kNull, pixels * 4);
  if (layout == LfbLayout::BruteForce || layout == LfbLayout::LinkedPages)
    locks.fill(0, pixels * 4);
  allocator.fill(0, 4);
  glMemoryBarrier(GL_ALL_BARRIER_BITS);
}

void GlRenderer::Impl::bindLfb() {
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LFB_COUNTS, counts.id);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LFB_DATA, data.id);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LFB_OFFSETS, offsets.id);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LFB_NEXT, next.id);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LFB_LOCKS, locks.id);
  glBindBufferBase(GL_ATOMIC_COUNTER_BUFFER, BINDING_LFB_ALLOCATOR, allocator.id);
}

void GlRenderer::Impl::setLfbUniforms(GLuint program, int w, int h, uint64_t cap) {
  glProgramUniform2ui(program, glGetUniformLocation(program, "uLfbSize"), GLuint(w), GLuint(h));
  if (const GLint loc = glGetUniformLocation(program, "uLfbCapacity"); loc >= 0)
    glProgramUniform1ui(program, loc, GLuint(std::min<uint64_t>(cap, gl::kNull)));
}

std::vector<uint32_t> GlRenderer::Impl::readCounts(LfbLayout layout, const LfbOptions& lo, int w,
                                                   int h) {
  const lfb::TiledViewport tiled(w, h);
  const uint64_t slots = gl::countSlotsOf(layout, w, h);
  std::vector<uint32_t> raw(slots);
  glGetNamedBufferSubData(counts.id, 0, GLsizeiptr(slots * 4), raw.data());
  std::vector<uint32_t> out(size_t(w) * size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t p = size_t(y) * size_t(w) + size_t(x);
      const uint32_t c = layout == LfbLayout::Coalesced
                             ? raw[lfb::tilesIndex(tiled, uint32_t(x), uint32_t(y))]
                             : raw[p];
      out[p] = layout == LfbLayout::BruteForce ? std::min(c, lo.bruteForceLayers) : c;
    }
  return out;
}

}  // namespace deepimage
