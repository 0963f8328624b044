// The GL capture: zero the tables, then for the two-pass layouts a count render, prefix sums
// on the GPU and an exact allocation before the main render; the linked layouts allocate from
// a prediction and render again when it was short, as on the CPU. The counts are then
// summarised on the GPU for the stats and the resolve.
#include <glm/gtc/type_ptr.hpp>

#include "gl/GlRendererImpl.h"
#include "lfb/LfbBase.h"

namespace deepimage {
void GlRenderer::Impl::capture(const Scene& s, const View& view, const GlRenderOptions& o,
                               GlFrame& frame) {
  const int w = o.width, h = o.height;
  const LfbLayout layout = o.layout;
  const LfbOptions& lo = o.lfb;
  const uint64_t pixels = uint64_t(w) * uint64_t(h);
  LfbStats& stats = frame.lfb;
  stats.layout = layout;
  // Until this capture completes, the LFB on the GPU is no frame's.
  capturedWidth = capturedHeight = 0;
  capturedGeometry = false;
  if (layout == LfbLayout::BruteForce && (lo.bruteForceLayers == 0 || lo.bruteForceLayers > 4096))
    throw Error("brute force LFB layers must be between 1 and 4096, not " +
                std::to_string(lo.bruteForceLayers));
  if (layout == LfbLayout::LinkedPages && (lo.pageSize < 1 || lo.pageSize > 64))
    throw Error("linked pages: page size must be between 1 and 64, not " +
                std::to_string(lo.pageSize));
  auto t = lfb::Clock::now();
  scene.upload(s);
  const double uploadMs = lfb::msSince(t);
  ensureFramebuffer(w, h);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glViewport(0, 0, w, h);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_BLEND);
  // The capture shaders negate clip y, so window row 0 (memory row 0, gl_FragCoord.y = 0.5) is
  // the CPU's top row and glReadPixels returns rows top first. Negating y rather than choosing
  // GL_UPPER_LEFT keeps llvmpipe's edge tie rule the CPU's top-left rule. It also turns
  // counter-clockwise faces clockwise. The CPU-exact path culls in its geometry shader.
  glFrontFace(GL_CW);
  if (o.cull == CullMode::None || o.exactInterpolation) {
    glDisable(GL_CULL_FACE);
  } else {
    glEnable(GL_CULL_FACE);
    glCullFace(o.cull == CullMode::Back ? GL_BACK : GL_FRONT);
  }
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);

  const uint64_t countSlots = gl::countSlotsOf(layout, w, h);
  const uint64_t blocks = countSlots / lfb::kBlockPixels;
  if (capacityLayout != layout) capacity = 0;
  capacityLayout = layout;
  if ((layout == LfbLayout::LinkedLists || layout == LfbLayout::LinkedPages) && capacity == 0) {
    const uint64_t fragments = lo.predictedFragments ? lo.predictedFragments : pixels * 8;
    capacity = layout == LfbLayout::LinkedLists
                   ? std::max<uint64_t>(fragments, 1)
                   : std::max<uint64_t>(fragments / lo.pageSize + pixels / 4, 1);
  }

  double wasted = 0.0;
  uint64_t total = 0;
  for (;;) {
    std::vector<StageTime> stages;
    t = lfb::Clock::now();
    ensureTables(layout, lo, pixels, countSlots);
    const double allocMs = lfb::msSince(t);

    timer->begin(stages, "zero tables");
    zeroTables(layout, pixels, countSlots);
    timer->end();
    stages.push_back({"geometry upload", uploadMs});
    if (allocMs > 0.05) stages.push_back({"allocate tables", allocMs});
    bindLfb();

    if (gl::twoPass(layout)) {
      captureRender(s, view, o, 0, stages, "count render");

      if (layout == LfbLayout::Linearized) {
        timer->begin(stages, "prefix sums");
        prefixSum(counts.id, offsets.id, uint32_t(pixels + 1));
      } else {
        timer->begin(stages, "block max + prefix scan");
        blockMaxScan(blocks);
      }
      timer->end();
      // The allocation needs the total on the CPU: the scan's last element.
      t = gl::afterGpu();
      uint32_t last = 0;
      const uint64_t lastIndex = layout == LfbLayout::Linearized ? pixels : blocks;
      glGetNamedBufferSubData(offsets.id, GLintptr(lastIndex * 4), 4, &last);
      const uint64_t slots =
          layout == LfbLayout::Linearized ? uint64_t(last) : uint64_t(last) * lfb::kBlockPixels;
      checkBudget(lo,
                  {.layout = layout,
                   .pixels = pixels,
                   .stored = layout == LfbLayout::Linearized ? slots : 0,
                   .countSlots = countSlots,
                   .slots = slots},
                  std::to_string(slots) + " fragment slots");
      data.ensure(slots * 8);
      stats.allocatedFragments = slots;
      stages.push_back({"allocate", lfb::msSince(t)});
      bindLfb();

      captureRender(s, view, o, 1, stages, "main render");
      timer->resolve();
      stats.stages = std::move(stages);
      break;
    }

    captureRender(s, view, o, 1, stages, "main render");
    if (layout == LfbLayout::BruteForce) {
      stats.allocatedFragments = pixels * lo.bruteForceLayers;
      timer->resolve();
      stats.stages = std::move(stages);
      break;
    }
    uint32_t needed = 0;
    glGetNamedBufferSubData(allocator.id, 0, 4, &needed);
    total = needed;
    if (needed <= capacity) {
      stats.allocatedFragments =
          layout == LfbLayout::LinkedLists ? capacity : capacity * lo.pageSize;
      timer->resolve();
      stats.stages = std::move(stages);
      break;
    }
    // Short: every node or page start was counted; grow to that and render again.
    ++stats.rerenders;
    capacity = needed;
    timer->resolve();
    for (const StageTime& st : stages) wasted += st.ms;
  }
  if (stats.rerenders)
    stats.stages.insert(stats.stages.begin(), {"short-allocation renders", wasted});

  // The counts summarised on the GPU (a few words read back, not a count per pixel): the
  // stats here, and the peak and BMA's intervals for the resolve.
  t = gl::afterGpu();
  captured = summarize(layout, lo, w, h, UINT32_MAX);
  capturedWidth = w;
  capturedHeight = h;
  capturedLayout = layout;
  capturedGeometry = o.captureGeometry;
  const uint64_t stored = gl::wide(captured.stored);
  const uint64_t dropped = gl::wide(captured.counted) - stored;
  stats.fragments = stored;
  stats.droppedFragments = dropped;
  stats.droppedPixels = captured.overLayers;
  stats.stages.push_back({"count summary", lfb::msSince(t)});
  frame.counts.clear();
  if (o.readCounts) {
    t = lfb::Clock::now();
    frame.counts = readCounts(layout, lo, w, h);
    stats.stages.push_back({"read counts", lfb::msSince(t)});
  }
  stats.raster.trianglesSubmitted = s.triangleCount();
  stats.raster.fragmentsPerPass.assign(gl::twoPass(layout) ? 2 : 1, stored + dropped);

  // Memory by part, as the CPU layouts report it, with the tables only the GPU keeps.
  stats.memory = lfb::layoutMemory({.layout = layout,
                                    .pixels = pixels,
                                    .stored = stored,
                                    .fragmentBytes = sizeof(Fragment),
                                    .layers = lo.bruteForceLayers,
                                    .pageSize = lo.pageSize,
                                    .capacity = capacity,
                                    .pagesUsed = std::min<uint64_t>(total, capacity),
                                    .countSlots = countSlots,
                                    .slots = stats.allocatedFragments},
                                   lfb::MemorySide::Gpu);
}

void GlRenderer::Impl::captureRender(const Scene& s, const View& view, const GlRenderOptions& o,
                                     int pass, std::vector<StageTime>& stages, const char* stage) {
  const bool geometry = o.captureGeometry && pass == 1;
  const GLuint program =
      captureProgram(o.layout, o.lfb, o.shading, pass, o.exactInterpolation, geometry);
  setLfbUniforms(program, o.width, o.height, capacity);
  if (geometry) {
    // A normal per fragment slot, at the slot's index: as many as the data buffer holds.
    normals.ensure(data.bytes / 2);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LFB_NORMALS, normals.id);
    const glm::mat3 eyeRotation(view.camera.viewMatrix());  // the CPU rasterizer's
    glProgramUniformMatrix3fv(program, glGetUniformLocation(program, "uEyeRotation"), 1, GL_FALSE,
                              glm::value_ptr(eyeRotation));
  }
  timer->begin(stages, stage);
  if (pass == 1 && gl::twoPass(o.layout)) {
    counts.fill(0, gl::countSlotsOf(o.layout, o.width, o.height) * 4);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  }
  scene.draw(s, view, program, o.width, o.height, o.cull);
  // The count pass feeds a compute scan; the last pass any reader.
  glMemoryBarrier(pass == 0 ? GL_SHADER_STORAGE_BARRIER_BIT : GL_ALL_BARRIER_BITS);
  timer->end();
}

}  // namespace deepimage
