#pragma once
// The OpenGL 4.5 backend: a headless EGL context, the five LFB layouts as GPU data structures
// filled by a capture shader, and the resolve techniques as fragment shaders (BMA through the
// stencil buffer, RBS with generated register sorts) or as compute shaders. Reports the same
// structures as the CPU backend (LfbStats, ResolveStats), with stage times from GL timer queries.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "deepimage/DeepImage.h"
#include "deepimage/Image.h"
#include "deepimage/Lfb.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Scene.h"
#include "deepimage/Technique.h"

namespace deepimage {

// Where the GL resolve runs. Fragment, the thesis's: a full-screen triangle, BMA through the
// stencil buffer. Compute: dispatches over the image, BMA through lists of pixels binned by
// interval; for GPUs whose fragment stage is narrow (compute chips have few ROPs). Both run the
// same sort and composite code and produce the same image.
enum class GlResolveStage { Fragment, Compute };
const char* toString(GlResolveStage stage);
// "fragment" or "compute"; throws Error otherwise.
GlResolveStage parseGlResolveStage(const std::string& name);

struct GlRenderOptions {
  int width = 0;
  int height = 0;
  CullMode cull = CullMode::None;
  Shading shading = Shading::Lit;
  LfbLayout layout = LfbLayout::Linearized;
  LfbOptions lfb;
  ResolveOptions resolve;
  // Interpolate as the CPU rasterizer does, to the bit (a geometry shader passes each
  // triangle's snapped vertices; the fragment shader evaluates the CPU's edge functions), so
  // depth order and colours match the CPU's wherever both cover a pixel. Off: GL's own
  // interpolation, cheaper, equal to within rounding.
  bool exactInterpolation = true;
  GlResolveStage resolveStage = GlResolveStage::Fragment;
  // Read every pixel's count back into GlFrame::counts (depth complexity, tests, deep files).
  // A real-time frame needs none: the resolve takes a summary the GPU reduces (peak, totals,
  // BMA's intervals), and PRESORT sizes its templates on the GPU too.
  bool readCounts = true;
  // Keep each fragment's eye-space normal (octahedral) beside it for readGeometricDeepImage:
  // with exactInterpolation the CPU's bits. Off, the capture shaders are the ones without it.
  bool captureGeometry = false;
};

struct GlFrame {
  Image image;   // row 0 at the top, like the CPU's
  LfbStats lfb;  // GPU stage times, memory by part, counts
  ResolveStats resolve;
  // Stored fragments per pixel, row-major, row 0 at the top (empty unless readCounts).
  std::vector<uint32_t> counts;
};

// Throws Error when the GL backend cannot run this layout and resolve (named in the message).
void checkGlSupport(LfbLayout layout, const ResolveOptions& resolve);

class GlRenderer {
 public:
  // Creates the context; throws Error listing what was tried when there is none.
  GlRenderer();
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  // "EGL Mesa surfaceless platform, llvmpipe (LLVM 15.0.6, 256 bits), OpenGL 4.5 (Core ...)"
  const std::string& description() const;

  // Captures the view into the layout's LFB on the GPU and resolves it. Linked lists and pages
  // allocate from a prediction and render again when short, as on the CPU.
  GlFrame render(const Scene& scene, const View& view, const GlRenderOptions& options);
  // The two halves of render(): capture fills frame.lfb (and frame.counts where asked);
  // resolve (any number of times, with any technique) reads the LFB the last capture left on
  // the GPU, which must be this frame's, with the same size and layout. RBS-G leaves the lists
  // sorted in place.
  GlFrame capture(const Scene& scene, const View& view, const GlRenderOptions& options);
  void resolve(glm::vec4 background, const GlRenderOptions& options, GlFrame& frame);
  // Every fragment of the last capture, read back from the GPU in the layout's storage order
  // (before any RBS-G resolve sorts them in place).
  DeepImage readDeepImage(const GlRenderOptions& options, const GlFrame& frame);
  // The same, and each fragment's normal (octahedral, parallel to fragments()) into normals
  // when the last capture kept them (captureGeometry); otherwise normals is left empty.
  DeepImage readDeepImage(const GlRenderOptions& options, const GlFrame& frame,
                          std::vector<uint32_t>& normals);

  // Compiles every program the CLI can select for this layout, technique and size class
  // (BASE with MAX_FRAGS up to maxFrags, BMA intervals up to it), for both resolve stages;
  // returns how many exist.
  size_t compilePermutations(LfbLayout layout, const LfbOptions& lfb, const ResolveOptions& resolve,
                             Shading shading, uint32_t maxFrags);

 private:
  struct Impl;
  std::unique_ptr<Impl> mImpl;
};

}  // namespace deepimage
