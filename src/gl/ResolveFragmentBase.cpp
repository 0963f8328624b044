// BASE as a fragment shader: one full-screen triangle whose program holds MAX_FRAGS, the next
// power of two at or above the peak (or the cap), for every pixel.
#include "gl/GlRendererImpl.h"

namespace deepimage {

void GlRenderer::Impl::resolveFragmentBase(const gl::ResolveJob& job, ResolveStats& stats) {
  useResolveProgram(job, stats.maxFrags, GlResolveStage::Fragment, false);
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glDisable(GL_STENCIL_TEST);
  timer->begin(stats.stages, "sort + composite");
  drawFullscreen();
  timer->end();
}

}  // namespace deepimage
