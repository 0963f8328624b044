// PRESORT's templates (thesis section 6.3, Presort.cpp on the CPU) built on the GPU from each
// 16x16 tile's centre pixel: the template sizes, scanned into offsets; only their total comes
// back, to size the templates' buffers.
#include "gl/GlRendererImpl.h"

namespace deepimage {

void GlRenderer::Impl::presortTemplates(const gl::ResolveJob& job, uint32_t peak,
                                        ResolveStats& stats) {
  const GlRenderOptions& o = job.options;
  const int w = o.width, h = o.height;
  const GLuint tilesX = job.tilesX, tilesY = job.tilesY;
  const auto t = gl::afterGpu();
  const uint32_t limit = std::min<uint32_t>(std::min(peak, job.cap), 65535);
  const uint64_t tiles = uint64_t(tilesX) * tilesY;
  presortOffsets.ensure((tiles + 1) * 4);
  presortOffsets.fill(0, (tiles + 1) * 4);
  const GLuint sizes = programs.get({"", "", "presort_offsets.comp", lfbDefines(o.layout, o.lfb)});
  setLfbUniforms(sizes, w, h, capacity);
  glProgramUniform2ui(sizes, glGetUniformLocation(sizes, "uTiles"), tilesX, tilesY);
  glProgramUniform1ui(sizes, glGetUniformLocation(sizes, "uLimit"), limit);
  glUseProgram(sizes);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_PRESORT_OFFSETS, presortOffsets.id);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  glDispatchCompute(GLuint((tiles + 63) / 64), 1, 1);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  prefixSum(presortOffsets.id, presortOffsets.id, uint32_t(tiles + 1));
  bindLfb();  // the scan used the LFB's bindings
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  uint32_t templateEntries = 0;
  glGetNamedBufferSubData(presortOffsets.id, GLintptr(tiles * 4), 4, &templateEntries);
  presortKeys.ensure(uint64_t(templateEntries) * 8);
  presortPerm.ensure(uint64_t(templateEntries) * 4);
  presortStats.ensure(4);
  presortStats.fill(0, 4);
  stats.stages.push_back({"presort offsets", lfb::msSince(t)});
  const GLuint program =
      programs.get({"", "", "presort_templates.comp", lfbDefines(o.layout, o.lfb)});
  setLfbUniforms(program, w, h, capacity);
  glProgramUniform2ui(program, glGetUniformLocation(program, "uTiles"), tilesX, tilesY);
  glUseProgram(program);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_PRESORT_OFFSETS, presortOffsets.id);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_PRESORT_KEYS, presortKeys.id);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_PRESORT_PERM, presortPerm.id);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_PRESORT_STATS, presortStats.id);
  timer->begin(stats.stages, "presort templates");
  glDispatchCompute((tilesX * tilesY + 63) / 64, 1, 1);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  timer->end();
}

}  // namespace deepimage
