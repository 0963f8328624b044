// The OpenGL backend's public calls: a frame is capture (Capture.cpp), then resolve
// (Resolve.cpp), then glReadPixels; GlRendererImpl.h lists where each step lives.
#include "deepimage/GlRenderer.h"

#include <array>
#include <cstring>

#include "deepimage/Srgb.h"
#include "gl/GlRendererImpl.h"

namespace deepimage {

const char* toString(GlResolveStage stage) {
  return stage == GlResolveStage::Compute ? "compute" : "fragment";
}

GlResolveStage parseGlResolveStage(const std::string& name) {
  if (name == "fragment") return GlResolveStage::Fragment;
  if (name == "compute") return GlResolveStage::Compute;
  throw Error("GL resolve stage '" + name + "': fragment or compute");
}

void checkGlSupport(LfbLayout layout, const ResolveOptions& resolve) {
  const Technique& t = resolve.technique;
  if (t.sort == SortKind::Std)
    throw Error("the GL backend has no REFERENCE technique (std::sort per pixel is CPU only)");
  if (t.sort == SortKind::Vq)
    throw Error("the GL backend has no BASE-VQ technique (Highway's vqsort is CPU only)");
  if (resolve.earlyExitVisibility > 0.0f && resolve.op == CompositeOperator::Over)
    throw Error("early exit needs front-to-back compositing (under); over runs back to front");
  if (resolve.earlyExitVisibility < 0.0f || resolve.earlyExitVisibility >= 1.0f)
    throw Error("early-exit visibility must be in [0, 1)");
  if (t.sort == SortKind::RegisterBlockGlobal) {
    if (!gl::addressable(layout))
      throw Error(std::string("RBS-G on the GL backend sorts lists in place and needs a layout "
                              "with addressable lists (brute-force, linearized, coalesced), not ") +
                  toString(layout));
    if (resolve.maxFrags)
      throw Error(
          "RBS-G on the GL backend sorts whole lists in place: --max-frags is not "
          "supported with it");
  }
}

GlRenderer::Impl::Impl() : timer(gl::makeStageTimer(gl::stageTimingFor(context.renderer()))) {
  glCreateVertexArrays(1, &emptyVao);
  // The CPU's tables as they are, so GL encodes and decodes sRGB to the CPU's bits; bound
  // once, as nothing else uses a uniform block.
  std::array<float, 512> tables;
  std::memcpy(tables.data(), kSrgbDecode, sizeof kSrgbDecode);
  std::memcpy(tables.data() + 256, kSrgbThreshold, sizeof kSrgbThreshold);
  glCreateBuffers(1, &srgbTables);
  glNamedBufferStorage(srgbTables, GLsizeiptr(sizeof tables), tables.data(), 0);
  glBindBufferBase(GL_UNIFORM_BUFFER, BINDING_SRGB_TABLES, srgbTables);
}

GlRenderer::Impl::~Impl() {
  scene.release();
  if (fbo) glDeleteFramebuffers(1, &fbo);
  if (colour) glDeleteTextures(1, &colour);
  if (stencil) glDeleteRenderbuffers(1, &stencil);
  glDeleteVertexArrays(1, &emptyVao);
  glDeleteBuffers(1, &srgbTables);
}

void GlRenderer::Impl::ensureFramebuffer(int w, int h) {
  if (fbo && fboWidth == w && fboHeight == h) return;
  if (fbo) glDeleteFramebuffers(1, &fbo);
  if (colour) glDeleteTextures(1, &colour);
  if (stencil) glDeleteRenderbuffers(1, &stencil);
  glCreateTextures(GL_TEXTURE_2D, 1, &colour);
  glTextureStorage2D(colour, 1, GL_RGBA32F, w, h);
  glCreateRenderbuffers(1, &stencil);
  glNamedRenderbufferStorage(stencil, GL_DEPTH24_STENCIL8, w, h);
  glCreateFramebuffers(1, &fbo);
  glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, colour, 0);
  glNamedFramebufferRenderbuffer(fbo, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, stencil);
  if (glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
    throw Error("the GL framebuffer is incomplete");
  fboWidth = w;
  fboHeight = h;
}

void GlRenderer::Impl::drawFullscreen() {
  glBindVertexArray(emptyVao);
  glDrawArrays(GL_TRIANGLES, 0, 3);
}

GlFrame GlRenderer::Impl::render(const Scene& s, const View& view, const GlRenderOptions& o) {
  if (o.width <= 0 || o.height <= 0 || o.width > 16384 || o.height > 16384)
    throw Error("image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                " is out of range (1 to 16384 per side)");
  checkGlSupport(o.layout, o.resolve);
  context.makeCurrent();
  GlFrame frame;
  capture(s, view, o, frame);
  resolve(s.background, o, frame);
  return frame;
}

GlRenderer::GlRenderer() : mImpl(std::make_unique<Impl>()) {}
GlRenderer::~GlRenderer() = default;

GlFrame GlRenderer::capture(const Scene& scene, const View& view, const GlRenderOptions& o) {
  if (o.width <= 0 || o.height <= 0 || o.width > 16384 || o.height > 16384)
    throw Error("image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                " is out of range (1 to 16384 per side)");
  mImpl->context.makeCurrent();
  GlFrame frame;
  mImpl->capture(scene, view, o, frame);
  return frame;
}

void GlRenderer::resolve(glm::vec4 background, const GlRenderOptions& o, GlFrame& frame) {
  mImpl->context.makeCurrent();
  mImpl->resolve(background, o, frame);
}

DeepImage GlRenderer::readDeepImage(const GlRenderOptions& o, const GlFrame& frame) {
  std::vector<uint32_t> normals;
  return readDeepImage(o, frame, normals);
}

DeepImage GlRenderer::readDeepImage(const GlRenderOptions& o, const GlFrame& frame,
                                    std::vector<uint32_t>& normals) {
  Impl& m = *mImpl;
  normals.clear();
  m.context.makeCurrent();
  const size_t pixels = size_t(o.width) * size_t(o.height);
  if (m.capturedWidth != o.width || m.capturedHeight != o.height || m.capturedLayout != o.layout)
    throw Error("GL read-back: the last capture was not of this size and layout");
  std::vector<uint32_t> readBack;
  if (frame.counts.size() != pixels) readBack = m.readCounts(o.layout, o.lfb, o.width, o.height);
  const std::vector<uint32_t>& counts = readBack.empty() ? frame.counts : readBack;
  std::vector<uint64_t> offsets(pixels + 1, 0);
  std::vector<uint32_t> offsets32(pixels);
  for (size_t p = 0; p < pixels; ++p) {
    offsets32[p] = uint32_t(offsets[p]);
    offsets[p + 1] = offsets[p] + counts[p];
  }
  if (offsets.back() >= gl::kNull)
    throw Error("GL read-back: too many fragments for 32-bit offsets");
  gl::Buffer in, out, outNormals;
  in.ensure(pixels * 4);
  glNamedBufferSubData(in.id, 0, GLsizeiptr(pixels * 4), offsets32.data());
  out.ensure(offsets.back() * 8);
  const bool geometry = m.capturedGeometry;
  gl::ShaderDefines defines = Impl::lfbDefines(o.layout, o.lfb);
  if (geometry) defines.push_back({"LFB_GEOMETRY", "1"});
  const GLuint program = m.programs.get({"", "", "lfb_export.comp", defines});
  Impl::setLfbUniforms(program, o.width, o.height, m.capacity);
  glUseProgram(program);
  m.bindLfb();
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_EXPORT_OFFSETS, in.id);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_EXPORT_DATA, out.id);
  if (geometry) {
    outNormals.ensure(offsets.back() * 4);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LFB_NORMALS, m.normals.id);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_EXPORT_NORMALS, outNormals.id);
  }
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  gl::dispatchLinear((pixels + 255) / 256);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
  std::vector<Fragment> fragments(offsets.back());
  if (!fragments.empty())
    glGetNamedBufferSubData(out.id, 0, GLsizeiptr(fragments.size() * 8), fragments.data());
  if (geometry) {
    normals.resize(fragments.size());
    if (!normals.empty())
      glGetNamedBufferSubData(outNormals.id, 0, GLsizeiptr(normals.size() * 4), normals.data());
  }
  return DeepImage(o.width, o.height, std::move(offsets), std::move(fragments));
}

const std::string& GlRenderer::description() const {
  return mImpl->context.description();
}

GlFrame GlRenderer::render(const Scene& scene, const View& view, const GlRenderOptions& options) {
  return mImpl->render(scene, view, options);
}

size_t GlRenderer::compilePermutations(LfbLayout layout, const LfbOptions& lfb,
                                       const ResolveOptions& resolve, Shading shading,
                                       uint32_t maxFrags) {
  checkGlSupport(layout, resolve);
  mImpl->context.makeCurrent();
  for (int pass = gl::twoPass(layout) ? 0 : 1; pass <= 1; ++pass)
    for (bool exact : {true, false}) mImpl->captureProgram(layout, lfb, shading, pass, exact);
  mImpl->computeProgram("prefix_sum.comp", {{"SCAN_MODE", "0"}});
  mImpl->computeProgram("prefix_sum.comp", {{"SCAN_MODE", "1"}});
  if (layout == LfbLayout::Coalesced) mImpl->computeProgram("block_max.comp");
  mImpl->programs.get({"", "", "lfb_export.comp", Impl::lfbDefines(layout, lfb)});
  mImpl->computeProgram("count_summary.comp", Impl::lfbDefines(layout, lfb));
  if (resolve.technique.presort) {
    mImpl->programs.get({"", "", "presort_offsets.comp", Impl::lfbDefines(layout, lfb)});
    mImpl->programs.get({"", "", "presort_templates.comp", Impl::lfbDefines(layout, lfb)});
  }
  const bool bma = gl::usesBma(resolve.technique);
  if (bma) {
    mImpl->maskProgram(layout, lfb);
    mImpl->computeProgram("bma_bin.comp", Impl::lfbDefines(layout, lfb));
  }
  // BASE sizes MAX_FRAGS to powers of two; BMA intervals have maxima 8, 16, 32, ...
  for (uint32_t m = bma ? 8 : 1; m <= maxFrags; m *= 2)
    for (GlResolveStage stage : {GlResolveStage::Fragment, GlResolveStage::Compute})
      mImpl->resolveProgram(layout, lfb, resolve, m, stage,
                            bma && stage == GlResolveStage::Compute);
  return mImpl->programs.size();
}

}  // namespace deepimage
