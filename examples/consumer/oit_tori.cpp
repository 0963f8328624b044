// Exact order-independent transparency through the library: capture the tori scene into a
// linearized LFB, resolve it with BMA-RBS-L, check it against the reference resolve, write a PNG.
#include <deepimage/DataPaths.h>
#include <deepimage/Error.h>
#include <deepimage/ImageIO.h>
#include <deepimage/Lfb.h>
#include <deepimage/SceneLibrary.h>
#include <deepimage/Technique.h>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUTPUT.png\n", argv[0]);
    return 2;
  }
  try {
    using namespace deepimage;
    const Scene scene = makeLibraryScene("tori", DataPaths::fromEnvironment());
    RasterOptions raster;
    raster.width = 320;
    raster.height = 240;
    const auto lfb = makeLfb(LfbLayout::Linearized);
    const LfbStats stats = captureLfb(*lfb, scene, scene.views.front(), raster);

    ResolveOptions fast;
    fast.technique = parseTechnique("BMA-RBS-L");
    const Image image = resolveLfb(*lfb, scene.background, fast);
    ResolveOptions reference;
    reference.technique = parseTechnique("REFERENCE");
    const bool exact = image.pixels == resolveLfb(*lfb, scene.background, reference).pixels;

    writeImage(argv[1], image);
    std::printf("%llu fragments, BMA-RBS-L %s the reference, wrote %s\n",
                static_cast<unsigned long long>(stats.fragments), exact ? "equals" : "DIFFERS from",
                argv[1]);
    return exact ? 0 : 1;
  } catch (const deepimage::Error& e) {
    std::fprintf(stderr, "oit_tori: %s\n", e.what());
    return 1;
  }
}
