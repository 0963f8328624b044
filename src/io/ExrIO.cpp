#include <ImfRgbaFile.h>
#include <ImfStdIO.h>

#include <cerrno>
#include <fstream>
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
    // Our own stream, flushed and checked here: OpenEXR's file flushes in its destructor and a
    // full disk there went unnoticed (an empty file, reported as written).
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw FileError(path.string(), "cannot open for writing: " + io::systemReason("?"));
    errno = 0;  // what a failed write below leaves in errno is the reason given
    try {
      io::useExrThreads();
      Imf::StdOFStream stream(out, temp.c_str());
      {
        Imf::Header header(image.width, image.height);
        header.compression() = Imf::PIZ_COMPRESSION;  // RgbaOutputFile's default for a name
        Imf::RgbaOutputFile file(stream, header, Imf::WRITE_RGBA);
        file.setFrameBuffer(pixels.data(), 1, size_t(image.width));
        file.writePixels(image.height);
      }  // the destructor writes the line offset table
    } catch (const std::exception& e) {
      throw FileError(path.string(), std::string("OpenEXR: ") + e.what());
    }
    out.flush();
    if (!out) throw FileError(path.string(), "cannot write: " + io::systemReason("write failed"));
  });
}

}  // namespace deepimage
