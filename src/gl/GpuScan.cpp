// The two-pass layouts' allocation on the GPU: prefix sums in blocks of 1024 (prefix_sum.comp,
// recursive over the blocks' totals), and for the coalesced LFB each block's longest list
// first (block_max.comp, thesis Algorithm 3). They run over bindings 0 to 2, which the LFB
// also uses: the caller binds the LFB again.
#include "gl/GlRendererImpl.h"

namespace deepimage {

void GlRenderer::Impl::prefixSum(GLuint in, GLuint out, uint32_t n, size_t level) {
  const uint32_t groups = (n + gl::kScanBlock - 1) / gl::kScanBlock;
  if (level >= scanSums.size()) throw Error("prefix sum over too many elements");
  scanSums[level].ensure(uint64_t(groups) * 4);
  const GLuint scan = computeProgram("prefix_sum.comp", {{"SCAN_MODE", "0"}});
  glUseProgram(scan);
  glProgramUniform1ui(scan, glGetUniformLocation(scan, "uCount"), n);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_SCAN_IN, in);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_SCAN_OUT, out);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_SCAN_SUMS, scanSums[level].id);
  gl::dispatchLinear(groups);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  if (groups == 1) return;
  prefixSum(scanSums[level].id, scanSums[level].id, groups, level + 1);
  const GLuint add = computeProgram("prefix_sum.comp", {{"SCAN_MODE", "1"}});
  glUseProgram(add);
  glProgramUniform1ui(add, glGetUniformLocation(add, "uCount"), n);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_SCAN_OUT, out);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_SCAN_SUMS, scanSums[level].id);
  gl::dispatchLinear(groups);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
}

void GlRenderer::Impl::blockMaxScan(uint64_t blocks) {
  const GLuint bm = computeProgram("block_max.comp");
  glUseProgram(bm);
  glProgramUniform1ui(bm, glGetUniformLocation(bm, "uBlocks"), GLuint(blocks));
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LFB_COUNTS, counts.id);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_BLOCK_MAX, blockMax.id);
  blockMax.fill(0, (blocks + 1) * 4);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  gl::dispatchLinear((blocks + 255) / 256);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  prefixSum(blockMax.id, offsets.id, uint32_t(blocks + 1));
}

}  // namespace deepimage
