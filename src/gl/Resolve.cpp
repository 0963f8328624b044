// The GL resolve's steps in order: check that the LFB on the GPU is this frame's, the count
// summary (again only under a MAX_FRAGS cap, which moves pixels between BMA's intervals),
// PRESORT's templates, then one of four paths (fragment or compute, BASE or BMA), and the
// image read back.
#include <bit>

#include "gl/GlRendererImpl.h"

namespace deepimage {

void GlRenderer::Impl::resolve(glm::vec4 bg, const GlRenderOptions& o, GlFrame& frame) {
  const int w = o.width, h = o.height;
  const ResolveOptions& r = o.resolve;
  if (!fbo || fboWidth != w || fboHeight != h || capturedWidth != w || capturedHeight != h ||
      capturedLayout != o.layout)
    throw Error("GL resolve: the last capture was not of this size and layout");
  checkGlSupport(o.layout, r);
  frame.resolve = ResolveStats{};
  ResolveStats& stats = frame.resolve;
  gl::ResolveJob job{o,
                     bg,
                     r.maxFrags ? r.maxFrags : UINT32_MAX,
                     {},
                     GLuint((w + 15) / 16),
                     GLuint((h + 15) / 16)};
  // The capture's summary holds the uncapped intervals; a cap moves pixels between them.
  gl::CountSummary cs = captured;
  if (r.maxFrags) {
    const auto t = gl::afterGpu();
    cs = summarize(o.layout, o.lfb, w, h, job.cap);
    stats.stages.push_back({"count summary", lfb::msSince(t)});
  }
  const uint32_t peak = cs.peak;
  stats.peak = peak;
  stats.maxFrags = r.maxFrags ? r.maxFrags : std::max(1u, std::bit_ceil(peak));
  stats.sortedPixels = cs.pixels;
  stats.droppedPixels = cs.overCap;
  stats.droppedFragments = gl::wide(cs.droppedByCap);
  for (size_t i = 0; i < std::size(cs.intervals); ++i)
    if (cs.intervals[i]) {
      job.intervals.resize(i + 1, 0);
      job.intervals[i] = cs.intervals[i];
    }

  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glViewport(0, 0, w, h);
  glDisable(GL_CULL_FACE);
  bindLfb();
  if (r.technique.presort) presortTemplates(job, peak, stats);

  const bool bma = gl::usesBma(r.technique);
  if (bma) stats.intervalPixels = job.intervals;
  if (o.resolveStage == GlResolveStage::Compute) {
    glBindImageTexture(BINDING_RESOLVE_IMAGE, colour, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    if (bma)
      resolveComputeBma(job, stats);
    else
      resolveComputeBase(job, stats);
    glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
  } else if (bma) {
    resolveFragmentBma(job, stats);
  } else {
    resolveFragmentBase(job, stats);
  }
  glMemoryBarrier(GL_ALL_BARRIER_BITS);
  timer->resolve();
  if (r.technique.presort) {
    uint32_t presorted = 0;
    glGetNamedBufferSubData(presortStats.id, 0, 4, &presorted);
    stats.presortedPixels = presorted;
  }

  const auto t = lfb::Clock::now();
  frame.image = Image(w, h);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, frame.image.pixels.data());
  if (const GLenum e = glGetError(); e != GL_NO_ERROR) {
    char code[16];
    std::snprintf(code, sizeof code, "0x%04x", unsigned(e));
    throw Error(std::string("OpenGL error ") + code + " during the frame");
  }
  stats.stages.push_back({"read image", lfb::msSince(t)});
}

GLuint GlRenderer::Impl::useResolveProgram(const gl::ResolveJob& job, uint32_t maxFrags,
                                           GlResolveStage stage, bool list) {
  const GlRenderOptions& o = job.options;
  const GLuint program = resolveProgram(o.layout, o.lfb, o.resolve, maxFrags, stage, list);
  const glm::vec4 bg = job.background;
  setLfbUniforms(program, job.options.width, job.options.height, capacity);
  glProgramUniform4f(program, glGetUniformLocation(program, "uBackground"), bg.r, bg.g, bg.b, bg.a);
  if (const GLint loc = glGetUniformLocation(program, "uEarlyExit"); loc >= 0)
    glProgramUniform1f(program, loc, job.options.resolve.earlyExitVisibility);
  if (const GLint loc = glGetUniformLocation(program, "uTiles"); loc >= 0)
    glProgramUniform2ui(program, loc, job.tilesX, job.tilesY);
  glUseProgram(program);
  return program;
}

}  // namespace deepimage
