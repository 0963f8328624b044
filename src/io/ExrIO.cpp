#include <ImfRgbaFile.h>
#include <ImfStdIO.h>

#include <algorithm>
#include <cerrno>
#include <cstddef>
#include <fstream>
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
    // Our own stream, flushed and checked here: OpenEXR's file flushes in its destructor and a
    // full disk there went unnoticed (an empty file, reported as written).
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw FileError(path.string(), "cannot open for writing: " + io::systemReason("?"));
    errno = 0;  // what a failed write below leaves in errno is the reason given
    try {
      io::useExrThreads();
      const auto box = [](const PixelWindow& w) {
        return Imath::Box2i(Imath::V2i(w.minX, w.minY), Imath::V2i(w.maxX, w.maxY));
      };
      Imf::StdOFStream stream(out, temp.c_str());
      {
        Imf::Header header(box(displayWindow), box(dataWindow));
        header.compression() = Imf::PIZ_COMPRESSION;  // RgbaOutputFile's default for a name
        Imf::RgbaOutputFile file(stream, header, Imf::WRITE_RGBA);
        // Halves a band of rows at a time: a copy of the whole image would double its memory.
        constexpr int kBandRows = 64;
        const size_t w = size_t(image.width);
        std::vector<Imf::Rgba> band;
        for (int r0 = 0; r0 < image.height; r0 += kBandRows) {
          const int r1 = std::min(image.height, r0 + kBandRows);
          band.resize(size_t(r1 - r0) * w);
          for (size_t i = 0; i < band.size(); ++i) {
            const glm::vec4& c = image.pixels[size_t(r0) * w + i];
            band[i] = Imf::Rgba(c.r, c.g, c.b, c.a);
          }
          // OpenEXR addresses pixel (x, y) as base + x + y * width.
          const int y0 = dataWindow.minY + r0;
          file.setFrameBuffer(band.data() - dataWindow.minX - ptrdiff_t(y0) * ptrdiff_t(w), 1, w);
          file.writePixels(r1 - r0);
        }
      }  // the destructor writes the line offset table
    } catch (const std::exception& e) {
      throw FileError(path.string(), std::string("OpenEXR: ") + e.what());
    }
    out.flush();
    if (!out) throw FileError(path.string(), "cannot write: " + io::systemReason("write failed"));
  });
}

}  // namespace deepimage
