// BMA as fragment shaders (thesis section 4.3): a mask pass per depth-complexity interval
// writes the interval into the stencil buffer, then one program per interval, specialised for
// its maximum, runs where the stencil EQUALs it.
#include "gl/GlRendererImpl.h"

namespace deepimage {

void GlRenderer::Impl::resolveFragmentBma(const gl::ResolveJob& job, ResolveStats& stats) {
  const GlRenderOptions& o = job.options;
  const std::vector<uint64_t>& intervals = job.intervals;
  const glm::vec4 bg = job.background;
  const GLuint mask = maskProgram(o.layout, o.lfb);
  setLfbUniforms(mask, o.width, o.height, capacity);
  glProgramUniform1ui(mask, glGetUniformLocation(mask, "uMaxFrags"), job.cap);
  const GLint locInterval = glGetUniformLocation(mask, "uInterval");
  timer->begin(stats.stages, "stencil masks");
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
  glStencilMask(0xff);
  glClearStencil(0);
  glClear(GL_STENCIL_BUFFER_BIT);
  glEnable(GL_STENCIL_TEST);
  glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
  glUseProgram(mask);
  for (uint32_t i = 0; i < intervals.size(); ++i) {
    if (!intervals[i]) continue;
    if (i >= 255) throw Error("depth complexity beyond the stencil buffer's 255 intervals");
    glProgramUniform1ui(mask, locInterval, i);
    glStencilFunc(GL_ALWAYS, GLint(i + 1), 0xff);
    drawFullscreen();
  }
  timer->end();
  timer->begin(stats.stages, "sort + composite");
  glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
  glClearColor(bg.r, bg.g, bg.b, bg.a);
  glClear(GL_COLOR_BUFFER_BIT);
  glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
  for (uint32_t i = 0; i < intervals.size(); ++i) {
    if (!intervals[i]) continue;
    useResolveProgram(job, std::min(bmaIntervalMax(i), job.cap), GlResolveStage::Fragment, false);
    glStencilFunc(GL_EQUAL, GLint(i + 1), 0xff);
    drawFullscreen();
  }
  timer->end();
  glDisable(GL_STENCIL_TEST);
}

}  // namespace deepimage
