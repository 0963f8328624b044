#include <ImfRgbaFile.h>

#include <vector>

#include "deepimage/AtomicFile.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#include "io/ExrThreads.h"

namespace deepimage {

void writeExr(const std::filesystem::path& path, const Image& image) {
  io::writeAtomically(path, [&](const std::filesystem::path& temp) {
    std::vector<Imf::Rgba> pixels(image.pixels.size());
    for (size_t i = 0; i < pixels.size(); ++i) {
      const glm::vec4& c = image.pixels[i];
      pixels[i] = Imf::Rgba(c.r, c.g, c.b, c.a);
    }
    try {
      io::useExrThreads();
      Imf::RgbaOutputFile file(temp.c_str(), image.width, image.height, Imf::WRITE_RGBA);
      file.setFrameBuffer(pixels.data(), 1, size_t(image.width));
      file.writePixels(image.height);
    } catch (const std::exception& e) {
      throw FileError(path.string(), std::string("OpenEXR: ") + e.what());
    }
  });
}

}  // namespace deepimage
