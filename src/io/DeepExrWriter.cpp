// Writing a DeepImage (fragments) or DeepSamples (float samples) as a deep scanline OpenEXR
// file with its windows, a band of rows at a time so the per-sample buffers stay small however
// large the image is.
#include <ImfChannelList.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepImageStateAttribute.h>
#include <ImfDeepScanLineOutputFile.h>
#include <ImfDeepScanLineOutputPart.h>
#include <ImfHeader.h>
#include <ImfIntAttribute.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfPartType.h>
#include <ImfStringAttribute.h>
#include <half.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <functional>
#include <vector>

#include "deepimage/AtomicFile.h"
#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"
#include "deepimage/Octahedral.h"
#include "io/DeepExrCamera.h"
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

// Linear premultiplied R, G, B, A of a fragment, as OpenEXR means: the fragment's sRGB codes
// decoded, times alpha.
std::array<float, 4> premultiplied(const Fragment& f) {
  const glm::vec4 c = unpackSrgb8Alpha8(f.rgba);
  return {c.r * c.a, c.g * c.a, c.b * c.a, c.a};
}

// Point samples at one depth, or volumes that overlap, make a pixel only "sorted"; samples out
// of depth order make it "messy".
Imf::DeepImageState stateOf(const DeepSamples& image) {
  Imf::DeepImageState state = Imf::DIS_TIDY;
  for (size_t p = 0; p < image.pixelCount(); ++p) {
    const auto list = image.pixel(p);
    for (size_t i = 1; i < list.size(); ++i) {
      const DeepSample& a = list[i - 1];
      const DeepSample& b = list[i];
      if (b.front < a.front || (b.front == a.front && b.back < a.back)) return Imf::DIS_MESSY;
      if (b.front < a.back || (b.front == a.front && b.back == a.back)) state = Imf::DIS_SORTED;
    }
  }
  return state;
}

// One band of rows for the file: each pixel's sample count and its samples, in order.
struct Band {
  std::vector<unsigned> counts;
  std::array<std::vector<float>, 9> floats;  // R G B A Z ZBack, and N.X N.Y N.Z with normals
};
using FillBand = std::function<void(int y0, int y1, Band& band)>;

size_t channelCount(const DeepExrGeometry& geometry) {
  return geometry.normals.empty() ? 6 : 9;
}

// aspect: the camera's (width / height of what it covers); 0: the display window's.
Imf::Header makeHeader(const PixelWindow& dataWindow, const PixelWindow& displayWindow,
                       Imf::DeepImageState state, DeepExrOptions o, const DeepExrGeometry& geometry,
                       float aspect = 0.0f) {
  const Imath::Box2i display(Imath::V2i(displayWindow.minX, displayWindow.minY),
                             Imath::V2i(displayWindow.maxX, displayWindow.maxY));
  const Imath::Box2i data(Imath::V2i(dataWindow.minX, dataWindow.minY),
                          Imath::V2i(dataWindow.maxX, dataWindow.maxY));
  Imf::Header header(display, data);  // pixel aspect 1
  header.compression() = Imf::ZIPS_COMPRESSION;
  header.setType(Imf::DEEPSCANLINE);
  const Imf::PixelType colorType = o.halfChannels ? Imf::HALF : Imf::FLOAT;
  for (const char* name : {"R", "G", "B", "A"}) header.channels().insert(name, colorType);
  header.channels().insert("Z", Imf::FLOAT);
  header.channels().insert("ZBack", Imf::FLOAT);
  header.insert("deepImageState", Imf::DeepImageStateAttribute(state));
  for (size_t c = 6; c < channelCount(geometry); ++c)
    header.channels().insert(io::kNormalChannels[c - 6], Imf::FLOAT);
  if (aspect <= 0.0f) aspect = float(displayWindow.width()) / float(displayWindow.height());
  if (geometry.camera) io::writeCameraAttributes(header, *geometry.camera, aspect);
  return header;
}

// The rows of the data window, a band at a time, into a deep scanline file or part.
template <class Output>
void writeBands(Output& file, const PixelWindow& dataWindow, DeepExrOptions o, size_t channels,
                const FillBand& fill) {
  const size_t w = size_t(dataWindow.width());
  Band band;
  std::array<std::vector<half>, 4> halves;  // R G B A when halfChannels
  std::array<std::vector<char*>, 9> pointers;
  for (int y0 = dataWindow.minY; y0 <= dataWindow.maxY; y0 += kBandRows) {
    const int y1 = std::min(dataWindow.maxY + 1, y0 + kBandRows);
    const size_t pixels = size_t(y1 - y0) * w;
    band.counts.assign(pixels, 0);
    for (auto& f : band.floats) f.clear();
    fill(y0, y1, band);
    const size_t samples = band.floats[4].size();
    if (o.halfChannels)
      for (size_t k = 0; k < 4; ++k) halves[k].assign(band.floats[k].begin(), band.floats[k].end());
    for (auto& ptrs : pointers) ptrs.assign(pixels, nullptr);
    size_t first = 0;
    for (size_t p = 0; p < pixels; ++p) {
      for (size_t c = 0; c < channels; ++c) {
        char* base = c < 4 && o.halfChannels
                         ? reinterpret_cast<char*>(halves[c].data() + first)
                         : reinterpret_cast<char*>(band.floats[c].data() + first);
        pointers[c][p] = base;
      }
      first += band.counts[p];
    }
    if (first != samples) throw Error("deep EXR writer: a band's counts and samples differ");

    // OpenEXR addresses pixel (x, y) as base + x * xStride + y * yStride, so the base points
    // (minX, y0) pixels before this band's buffers.
    Imf::DeepFrameBuffer fb;
    const ptrdiff_t before = ptrdiff_t(y0) * ptrdiff_t(w) + dataWindow.minX;
    fb.insertSampleCountSlice(Imf::Slice(Imf::UINT,
                                         reinterpret_cast<char*>(band.counts.data() - before),
                                         sizeof(unsigned), sizeof(unsigned) * w));
    const auto& names = io::kDeepChannels;
    for (size_t c = 0; c < channels; ++c) {
      const bool isHalf = c < 4 && o.halfChannels;
      fb.insert(names[c],
                Imf::DeepSlice(isHalf ? Imf::HALF : Imf::FLOAT,
                               reinterpret_cast<char*>(pointers[c].data() - before), sizeof(char*),
                               sizeof(char*) * w, isHalf ? sizeof(half) : sizeof(float)));
    }
    file.setFrameBuffer(fb);
    file.writePixels(y1 - y0);
  }
}

void writeFile(const std::filesystem::path& temp, const PixelWindow& dataWindow,
               const PixelWindow& displayWindow, Imf::DeepImageState state, DeepExrOptions o,
               const FillBand& fill, const DeepExrGeometry& geometry = {}) {
  const Imf::Header header = makeHeader(dataWindow, displayWindow, state, o, geometry);
  io::useExrThreads();
  Imf::DeepScanLineOutputFile file(temp.c_str(), header);
  writeBands(file, dataWindow, o, channelCount(geometry), fill);
}

void writeAtomicallyAs(const std::filesystem::path& path,
                       const std::function<void(const std::filesystem::path&)>& write) {
  io::writeAtomically(path, [&](const std::filesystem::path& temp) {
    try {
      write(temp);
    } catch (const Error&) {
      throw;
    } catch (const std::exception& e) {
      throw FileError(path.string(), std::string("OpenEXR: ") + e.what());
    }
  });
}

// An image with its geometry, sorted (normals with their fragments), and what fills a band of
// its rows: colour and depths, and normals in world space when there are any.
struct SortedGeometric {
  DeepImage image;
  std::vector<uint32_t> normals;
  const Camera* camera;
  glm::mat3 eyeToWorld{1.0f};  // the transpose of the view's rotation

  SortedGeometric(const DeepImage& in, const DeepExrGeometry& geometry)
      : image(in),
        normals(geometry.normals.begin(), geometry.normals.end()),
        camera(geometry.camera) {
    if (normals.empty())
      image.sortPixels();
    else
      image.sortPixels(std::span<uint32_t>(normals));
    if (camera) eyeToWorld = glm::transpose(glm::mat3(camera->viewMatrix()));
  }
  DeepExrGeometry written() const { return {normals, camera}; }
  FillBand fill() const {
    return [this](int y0, int y1, Band& band) {
      const size_t w = size_t(image.width());
      const int minY = image.dataWindow().minY;
      const size_t p0 = size_t(y0 - minY) * w;
      const size_t p1 = size_t(y1 - minY) * w;
      for (size_t p = p0; p < p1; ++p) {
        band.counts[p - p0] = image.count(p);
        const uint64_t first = image.offsets()[p];
        const auto list = image.pixel(p);
        for (size_t k = 0; k < list.size(); ++k) {
          const std::array<float, 4> c = premultiplied(list[k]);
          for (size_t i = 0; i < 4; ++i) band.floats[i].push_back(c[i]);
          band.floats[4].push_back(list[k].depth);
          band.floats[5].push_back(list[k].depth);
          if (normals.empty()) continue;
          const glm::vec3 n = eyeToWorld * decodeOctahedral(normals[first + k]);
          for (int i = 0; i < 3; ++i) band.floats[6 + size_t(i)].push_back(n[i]);
        }
      }
    };
  }
};

void checkGeometric(const std::filesystem::path& path, const DeepImage& image,
                    const DeepExrGeometry& geometry) {
  if (image.width() <= 0 || image.height() <= 0)
    throw FileError(path.string(), "cannot write an empty deep image");
  if (!geometry.normals.empty() && geometry.normals.size() != image.fragmentCount())
    throw Error("writeDeepExr: " + std::to_string(geometry.normals.size()) + " normals for " +
                std::to_string(image.fragmentCount()) + " fragments");
  if (!geometry.normals.empty() && !geometry.camera)
    throw Error("writeDeepExr: normals need the capture camera (they are written in world space)");
}

}  // namespace

void writeDeepExr(const std::filesystem::path& path, const DeepImage& image,
                  DeepExrOptions options) {
  if (image.width() <= 0 || image.height() <= 0)
    throw FileError(path.string(), "cannot write an empty deep image");
  DeepImage sorted = image;
  sorted.sortPixels();
  const size_t w = size_t(sorted.width());
  const int minY = sorted.dataWindow().minY;
  writeAtomicallyAs(path, [&](const std::filesystem::path& temp) {
    writeFile(temp, sorted.dataWindow(), sorted.displayWindow(), stateOf(sorted), options,
              [&](int y0, int y1, Band& band) {
                const size_t p0 = size_t(y0 - minY) * w;
                const size_t p1 = size_t(y1 - minY) * w;
                for (size_t p = p0; p < p1; ++p) {
                  band.counts[p - p0] = sorted.count(p);
                  for (const Fragment& f : sorted.pixel(p)) {
                    const std::array<float, 4> c = premultiplied(f);
                    for (size_t k = 0; k < 4; ++k) band.floats[k].push_back(c[k]);
                    band.floats[4].push_back(f.depth);
                    band.floats[5].push_back(f.depth);
                  }
                }
              });
  });
}

void writeDeepExr(const std::filesystem::path& path, const DeepImage& image,
                  const DeepExrGeometry& geometry, DeepExrOptions options) {
  checkGeometric(path, image, geometry);
  const SortedGeometric sorted(image, geometry);
  writeAtomicallyAs(path, [&](const std::filesystem::path& temp) {
    writeFile(temp, sorted.image.dataWindow(), sorted.image.displayWindow(), stateOf(sorted.image),
              options, sorted.fill(), sorted.written());
  });
}

void writeDeepExrParts(const std::filesystem::path& path, std::span<const DeepExrPart> parts,
                       DeepExrOptions options) {
  if (parts.empty()) throw FileError(path.string(), "cannot write a deep file of no parts");
  std::vector<SortedGeometric> sorted;
  std::vector<Imf::Header> headers;
  sorted.reserve(parts.size());
  for (const DeepExrPart& part : parts) {
    if (!part.image) throw Error("writeDeepExrParts: part '" + part.name + "' has no image");
    checkGeometric(path, *part.image, part.geometry);
    for (const Imf::Header& h : headers)
      if (h.name() == part.name)
        throw Error("writeDeepExrParts: two parts are named '" + part.name + "'");
    const SortedGeometric& s = sorted.emplace_back(*part.image, part.geometry);
    // OpenEXR's parts share one display window (the first's); each camera covers its own part.
    const PixelWindow& data = s.image.dataWindow();
    Imf::Header header =
        makeHeader(data, sorted[0].image.displayWindow(), stateOf(s.image), options, s.written(),
                   float(data.width()) / float(data.height()));
    header.setName(part.name);
    if (part.mipmapLevel >= 0)
      header.insert("deepimage:mipmapLevel", Imf::IntAttribute(part.mipmapLevel));
    if (!part.mipmapMethod.empty())
      header.insert("deepimage:mipmap", Imf::StringAttribute(part.mipmapMethod));
    headers.push_back(std::move(header));
  }
  writeAtomicallyAs(path, [&](const std::filesystem::path& temp) {
    io::useExrThreads();
    Imf::MultiPartOutputFile file(temp.c_str(), headers.data(), int(headers.size()));
    for (size_t i = 0; i < sorted.size(); ++i) {
      Imf::DeepScanLineOutputPart part(file, int(i));
      writeBands(part, sorted[i].image.dataWindow(), options, channelCount(sorted[i].written()),
                 sorted[i].fill());
    }
  });
}

void writeDeepExr(const std::filesystem::path& path, const DeepSamples& image,
                  DeepExrOptions options) {
  if (image.dataWindow.empty() || image.displayWindow.empty())
    throw FileError(path.string(), "cannot write a deep image with an empty window");
  if (image.offsets.size() != image.pixelCount() + 1 ||
      image.offsets.back() != image.samples.size())
    throw Error("writeDeepExr: offsets do not match the window and sample count");
  const size_t w = size_t(image.dataWindow.width());
  const int minY = image.dataWindow.minY;
  writeAtomicallyAs(path, [&](const std::filesystem::path& temp) {
    writeFile(temp, image.dataWindow, image.displayWindow, stateOf(image), options,
              [&](int y0, int y1, Band& band) {
                const size_t p0 = size_t(y0 - minY) * w;
                const size_t p1 = size_t(y1 - minY) * w;
                for (size_t p = p0; p < p1; ++p) {
                  band.counts[p - p0] = unsigned(image.offsets[p + 1] - image.offsets[p]);
                  for (const DeepSample& s : image.pixel(p)) {
                    const float values[6] = {s.r, s.g, s.b, s.a, s.front, s.back};
                    for (size_t k = 0; k < 6; ++k) band.floats[k].push_back(values[k]);
                  }
                }
              });
  });
}

}  // namespace deepimage
