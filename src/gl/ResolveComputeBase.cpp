// BASE as a compute shader: one dispatch of 8x8 tiles over the image.
#include "gl/GlRendererImpl.h"

namespace deepimage {

void GlRenderer::Impl::clearResolveImage(glm::vec4 background) {
  // BMA's lists leave out pixels without fragments; BASE writes every pixel, and the clear (a
  // few microseconds on a GPU) means a dispatch that missed some cannot pass for right by
  // leaving the last frame's image behind.
  glClearTexImage(colour, 0, GL_RGBA, GL_FLOAT, &background[0]);
  glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
}

void GlRenderer::Impl::resolveComputeBase(const gl::ResolveJob& job, ResolveStats& stats) {
  const GlRenderOptions& o = job.options;
  useResolveProgram(job, stats.maxFrags, GlResolveStage::Compute, false);
  timer->begin(stats.stages, "sort + composite");
  clearResolveImage(job.background);
  glDispatchCompute(GLuint((o.width + 7) / 8), GLuint((o.height + 7) / 8), 1);
  timer->end();
}

}  // namespace deepimage
