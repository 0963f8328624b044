// What the resolve needs of the per-pixel counts (peak, totals, BMA's intervals), reduced on
// the GPU by count_summary.comp: a frame reads back a few words instead of every count.
#include "gl/GlRendererImpl.h"

namespace deepimage {

gl::CountSummary GlRenderer::Impl::summarize(LfbLayout layout, const LfbOptions& lo, int w, int h,
                                             uint32_t cap) {
  summary.ensure(sizeof(gl::CountSummary));
  summary.fill(0, sizeof(gl::CountSummary));
  const GLuint program = computeProgram("count_summary.comp", lfbDefines(layout, lo));
  setLfbUniforms(program, w, h, capacity);
  glProgramUniform1ui(program, glGetUniformLocation(program, "uMaxFrags"), cap);
  glUseProgram(program);
  bindLfb();
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_COUNT_SUMMARY, summary.id);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  gl::dispatchLinear((uint64_t(w) * uint64_t(h) + 255) / 256);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  gl::CountSummary c{};
  glGetNamedBufferSubData(summary.id, 0, sizeof c, &c);
  return c;
}

}  // namespace deepimage
