#include <ImfRgbaFile.h>

#include <cstddef>
#include <vector>

#include "deepimage/AtomicFile.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#include "io/ExrThreads.h"

namespace deepimage {

void writeExr(const std::filesystem::path& path, const Image& image) {
  writeExr(path, image, PixelWindow::ofSize(image.width, image.height),
           PixelWindow::ofSize(image.width, image.height));
}

void writeExr(const std::filesystem::path& path, const Image& image, const PixelWindow& dataWindow,
              const PixelWindow& displayWindow) {
  if (dataWindow.width() != image.width || dataWindow.height() != image.height)
    throw Error("writeExr: the data window is not the image's size");
  io::writeAtomically(path, [&](const std::filesystem::path& temp) {
    std::vector<Imf::Rgba> pixels(image.pixels.size());
    for (size_t i = 0; i < pixels.size(); ++i) {
      const glm::vec4& c = image.pixels[i];
      pixels[i] = Imf::Rgba(c.r, c.g, c.b, c.a);
    }
    try {
      io::useExrThreads();
      const auto box = [](const PixelWindow& w) {
        return Imath::Box2i(Imath::V2i(w.minX, w.minY), Imath::V2i(w.maxX, w.maxY));
      };
      Imf::RgbaOutputFile file(temp.c_str(), box(displayWindow), box(dataWindow), Imf::WRITE_RGBA);
      // OpenEXR addresses pixel (x, y) as base + x + y * width.
      file.setFrameBuffer(
          pixels.data() - dataWindow.minX - ptrdiff_t(dataWindow.minY) * ptrdiff_t(image.width), 1,
          size_t(image.width));
      file.writePixels(image.height);
    } catch (const std::exception& e) {
      throw FileError(path.string(), std::string("OpenEXR: ") + e.what());
    }
  });
}

}  // namespace deepimage
