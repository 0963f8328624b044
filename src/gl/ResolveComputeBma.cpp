// BMA as compute shaders, without a stencil buffer: each covered pixel appended to its
// interval's list (bma_bin.comp), from cursors at the intervals' exclusive sums, then one
// dispatch per interval over its list, with that interval's program.
#include "gl/GlRendererImpl.h"

namespace deepimage {

void GlRenderer::Impl::resolveComputeBma(const gl::ResolveJob& job, ResolveStats& stats) {
  const GlRenderOptions& o = job.options;
  const std::vector<uint64_t>& intervals = job.intervals;
  std::vector<uint32_t> begins(intervals.size() + 1, 0);
  for (size_t i = 0; i < intervals.size(); ++i) begins[i + 1] = begins[i] + uint32_t(intervals[i]);
  intervalCursors.ensure(begins.size() * 4);
  glNamedBufferSubData(intervalCursors.id, 0, GLsizeiptr(begins.size() * 4), begins.data());
  intervalPixels.ensure(uint64_t(begins.back()) * 4);
  const GLuint bin = computeProgram("bma_bin.comp", lfbDefines(o.layout, o.lfb));
  setLfbUniforms(bin, o.width, o.height, capacity);
  glProgramUniform1ui(bin, glGetUniformLocation(bin, "uMaxFrags"), job.cap);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_INTERVAL_PIXELS, intervalPixels.id);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_INTERVAL_CURSORS, intervalCursors.id);
  glUseProgram(bin);
  timer->begin(stats.stages, "interval lists");
  gl::dispatchLinear((uint64_t(o.width) * uint64_t(o.height) + 255) / 256);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  timer->end();
  timer->begin(stats.stages, "sort + composite");
  clearResolveImage(job.background);
  for (uint32_t i = 0; i < intervals.size(); ++i) {
    if (!intervals[i]) continue;
    const GLuint program =
        useResolveProgram(job, std::min(bmaIntervalMax(i), job.cap), GlResolveStage::Compute, true);
    glProgramUniform1ui(program, glGetUniformLocation(program, "uListBegin"), begins[i]);
    glProgramUniform1ui(program, glGetUniformLocation(program, "uListCount"),
                        uint32_t(intervals[i]));
    gl::dispatchLinear((intervals[i] + 63) / 64);
  }
  timer->end();
}

}  // namespace deepimage
