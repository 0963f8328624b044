// Writing a DeepImage as a deep scanline OpenEXR file, a band of rows at a time so the
// per-sample buffers stay small however large the image is.
#include <ImfChannelList.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepImageStateAttribute.h>
#include <ImfDeepScanLineOutputFile.h>
#include <ImfHeader.h>
#include <ImfPartType.h>
#include <half.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <vector>

#include "deepimage/AtomicFile.h"
#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"
#include "io/ExrThreads.h"

namespace deepimage {
namespace {

constexpr int kBandRows = 64;

// Point samples at one depth overlap in OpenEXR's terms, so such a pixel is only "sorted".
Imf::DeepImageState stateOf(const DeepImage& sorted) {
  for (size_t p = 0; p < sorted.pixelCount(); ++p) {
    const auto list = sorted.pixel(p);
    for (size_t i = 1; i < list.size(); ++i)
      if (list[i].depth == list[i - 1].depth) return Imf::DIS_SORTED;
  }
  return Imf::DIS_TIDY;
}

void writeFile(const std::filesystem::path& temp, const DeepImage& sorted, DeepExrOptions o) {
  const int width = sorted.width();
  const int height = sorted.height();
  Imf::Header header(width, height);  // data window = display window, pixel aspect 1
  header.compression() = Imf::ZIPS_COMPRESSION;
  header.setType(Imf::DEEPSCANLINE);
  const Imf::PixelType colorType = o.halfChannels ? Imf::HALF : Imf::FLOAT;
  for (const char* name : {"R", "G", "B", "A"}) header.channels().insert(name, colorType);
  header.channels().insert("Z", Imf::FLOAT);
  header.channels().insert("ZBack", Imf::FLOAT);
  header.insert("deepImageState", Imf::DeepImageStateAttribute(stateOf(sorted)));
  io::useExrThreads();
  Imf::DeepScanLineOutputFile file(temp.c_str(), header);

  const size_t w = size_t(width);
  std::vector<unsigned> counts;
  std::array<std::vector<float>, 6> floats;  // R G B A Z ZBack
  std::array<std::vector<half>, 4> halves;   // R G B A when halfChannels
  std::array<std::vector<char*>, 6> pointers;
  for (int y0 = 0; y0 < height; y0 += kBandRows) {
    const int y1 = std::min(height, y0 + kBandRows);
    const size_t p0 = size_t(y0) * w;
    const size_t p1 = size_t(y1) * w;
    const uint64_t s0 = sorted.offsets()[p0];
    const size_t samples = size_t(sorted.offsets()[p1] - s0);
    counts.assign(p1 - p0, 0);
    for (auto& f : floats) f.resize(samples);
    if (o.halfChannels)
      for (auto& h : halves) h.resize(samples);
    for (auto& ptrs : pointers) ptrs.assign(p1 - p0, nullptr);
    for (size_t p = p0; p < p1; ++p) {
      counts[p - p0] = sorted.count(p);
      const size_t first = size_t(sorted.offsets()[p] - s0);
      for (size_t c = 0; c < 6; ++c) {
        char* base = c < 4 && o.halfChannels ? reinterpret_cast<char*>(halves[c].data() + first)
                                             : reinterpret_cast<char*>(floats[c].data() + first);
        pointers[c][p - p0] = base;
      }
    }
    const std::span<const Fragment> frags(sorted.fragments().data() + s0, samples);
    for (size_t s = 0; s < samples; ++s) {
      // Linear premultiplied, as OpenEXR means: the fragment's sRGB codes decoded, times alpha.
      const glm::vec4 c = unpackSrgb8Alpha8(frags[s].rgba);
      const float premul[4] = {c.r * c.a, c.g * c.a, c.b * c.a, c.a};
      for (size_t k = 0; k < 4; ++k) {
        if (o.halfChannels)
          halves[k][s] = half(premul[k]);
        else
          floats[k][s] = premul[k];
      }
      floats[4][s] = frags[s].depth;
      floats[5][s] = frags[s].depth;
    }

    // OpenEXR addresses pixel (x, y) as base + x * xStride + y * yStride, so the base points
    // y0 rows before this band's buffers.
    Imf::DeepFrameBuffer fb;
    const ptrdiff_t rowsBefore = ptrdiff_t(y0) * ptrdiff_t(w);
    fb.insertSampleCountSlice(Imf::Slice(Imf::UINT,
                                         reinterpret_cast<char*>(counts.data() - rowsBefore),
                                         sizeof(unsigned), sizeof(unsigned) * w));
    const char* names[6] = {"R", "G", "B", "A", "Z", "ZBack"};
    for (size_t c = 0; c < 6; ++c) {
      const bool isHalf = c < 4 && o.halfChannels;
      fb.insert(names[c], Imf::DeepSlice(isHalf ? Imf::HALF : Imf::FLOAT,
                                         reinterpret_cast<char*>(pointers[c].data() - rowsBefore),
                                         sizeof(char*), sizeof(char*) * w,
                                         isHalf ? sizeof(half) : sizeof(float)));
    }
    file.setFrameBuffer(fb);
    file.writePixels(y1 - y0);
  }
}

}  // namespace

void writeDeepExr(const std::filesystem::path& path, const DeepImage& image,
                  DeepExrOptions options) {
  if (image.width() <= 0 || image.height() <= 0)
    throw FileError(path.string(), "cannot write an empty deep image");
  DeepImage sorted = image;
  sorted.sortPixels();
  io::writeAtomically(path, [&](const std::filesystem::path& temp) {
    try {
      writeFile(temp, sorted, options);
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw FileError(path.string(), std::string("OpenEXR: ") + e.what());
    }
  });
}

}  // namespace deepimage
