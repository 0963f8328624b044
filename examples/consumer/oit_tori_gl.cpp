// The tori on the OpenGL backend through the library: capture and resolve on the GPU (or on
// llvmpipe), then compare with the CPU backend's image, which it equals to the bit.
#include <deepimage/DataPaths.h>
#include <deepimage/Error.h>
#include <deepimage/GlRenderer.h>
#include <deepimage/Lfb.h>
#include <deepimage/SceneLibrary.h>
#include <deepimage/Technique.h>

#include <cstdio>

int main() {
  try {
    using namespace deepimage;
    const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
    const View& view = scene.views.front();
    GlRenderer gl;  // throws, listing what it tried, where no context can be made
    GlRenderOptions options;
    options.width = 160;
    options.height = 120;
    options.resolve.technique = parseTechnique("BMA-RBS-L");
    options.resolveStage = GlResolveStage::Compute;
    const GlFrame frame = gl.render(scene, view, options);

    RasterOptions raster;
    raster.width = options.width;
    raster.height = options.height;
    const auto lfb = makeLfb(LfbLayout::Linearized);
    captureLfb(*lfb, scene, view, raster);
    const bool same = frame.image.pixels == resolveLfb(*lfb, scene.background, {}).pixels;
    std::printf("%s: %llu fragments, %s the CPU backend's image\n", gl.description().c_str(),
                static_cast<unsigned long long>(frame.lfb.fragments), same ? "equals" : "DIFFERS from");
    return same ? 0 : 1;
  } catch (const deepimage::Error& e) {
    std::fprintf(stderr, "oit_tori_gl: %s\n", e.what());
    return 1;
  }
}
