// Flat OpenEXR input, for `deepimage compare` and tests: RGBA over the display window.
#include <ImfMultiPartInputFile.h>
#include <ImfPartType.h>
#include <ImfRgbaFile.h>

#include <vector>

#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#include "io/ExrThreads.h"

namespace deepimage {

Image readExr(const std::filesystem::path& path) {
  const std::string name = path.string();
  try {
    io::useExrThreads();
    {
      Imf::MultiPartInputFile parts(name.c_str());
      if (parts.header(0).hasType() && Imf::isDeepData(parts.header(0).type()))
        throw FileError(name, "a deep OpenEXR file, not a flat one (flatten it first)");
    }
    Imf::RgbaInputFile file(name.c_str());
    const Imath::Box2i display = file.displayWindow();
    const Imath::Box2i data = file.dataWindow();
    const int width = display.max.x - display.min.x + 1;
    const int height = display.max.y - display.min.y + 1;
    const int dataWidth = data.max.x - data.min.x + 1;
    const int dataHeight = data.max.y - data.min.y + 1;
    std::vector<Imf::Rgba> pixels(size_t(dataWidth) * size_t(dataHeight));
    file.setFrameBuffer(pixels.data() - data.min.x - ptrdiff_t(data.min.y) * dataWidth, 1,
                        size_t(dataWidth));
    file.readPixels(data.min.y, data.max.y);
    Image out(width, height);
    for (int y = data.min.y; y <= data.max.y; ++y)
      for (int x = data.min.x; x <= data.max.x; ++x) {
        const int ox = x - display.min.x, oy = y - display.min.y;
        if (ox < 0 || oy < 0 || ox >= width || oy >= height) continue;
        const Imf::Rgba& p =
            pixels[size_t(y - data.min.y) * size_t(dataWidth) + size_t(x - data.min.x)];
        out.at(ox, oy) = glm::vec4(float(p.r), float(p.g), float(p.b), float(p.a));
      }
    return out;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw FileError(name, std::string("cannot read OpenEXR: ") + e.what());
  }
}

}  // namespace deepimage
