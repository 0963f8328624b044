#pragma once
// Deep OpenEXR files written with OpenEXR directly (not deepimage's writer), as production
// tools write them: any data and display windows, half or float colour, volume samples.
#include <ImfChannelList.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepScanLineOutputFile.h>
#include <ImfHeader.h>
#include <ImfPartType.h>
#include <half.h>

#include <cstdint>
#include <filesystem>
#include <random>
#include <vector>

namespace deepimage::test {

struct LayerSample {
  float r = 0.0f, g = 0.0f, b = 0.0f, a = 0.0f;  // premultiplied
  float z = 0.0f;
  float zBack = 0.0f;
};

struct LayerFile {
  Imath::Box2i dataWindow;
  Imath::Box2i displayWindow;
  bool halfColour = true;
  bool withZBack = true;
  std::vector<std::vector<LayerSample>> pixels;  // the data window, row by row
};

inline void writeLayer(const std::filesystem::path& path, const LayerFile& layer) {
  Imf::Header header(layer.displayWindow, layer.dataWindow);
  header.compression() = Imf::ZIPS_COMPRESSION;
  header.setType(Imf::DEEPSCANLINE);
  const Imf::PixelType colour = layer.halfColour ? Imf::HALF : Imf::FLOAT;
  for (const char* c : {"R", "G", "B", "A"}) header.channels().insert(c, colour);
  header.channels().insert("Z", Imf::FLOAT);
  if (layer.withZBack) header.channels().insert("ZBack", Imf::FLOAT);
  const int width = layer.dataWindow.max.x - layer.dataWindow.min.x + 1;
  const size_t pixels = layer.pixels.size();
  std::vector<unsigned> counts(pixels);
  std::vector<std::vector<half>> halves(4);
  std::vector<std::vector<float>> floats(6);
  for (size_t p = 0; p < pixels; ++p) {
    counts[p] = unsigned(layer.pixels[p].size());
    for (const LayerSample& s : layer.pixels[p]) {
      const float v[6] = {s.r, s.g, s.b, s.a, s.z, s.zBack};
      for (size_t c = 0; c < 6; ++c) floats[c].push_back(v[c]);
      for (size_t c = 0; c < 4; ++c) halves[c].push_back(half(v[c]));
    }
  }
  std::vector<std::vector<char*>> pointers(6, std::vector<char*>(pixels));
  for (size_t c = 0; c < 6; ++c) {
    size_t at = 0;
    for (size_t p = 0; p < pixels; ++p) {
      pointers[c][p] = c < 4 && layer.halfColour ? reinterpret_cast<char*>(halves[c].data() + at)
                                                 : reinterpret_cast<char*>(floats[c].data() + at);
      at += counts[p];
    }
  }
  // OpenEXR addresses pixel (x, y) as base + x * xStride + y * yStride.
  const ptrdiff_t before =
      ptrdiff_t(layer.dataWindow.min.x) + ptrdiff_t(layer.dataWindow.min.y) * width;
  Imf::DeepFrameBuffer fb;
  fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts.data() - before),
                                       sizeof(unsigned), sizeof(unsigned) * size_t(width)));
  const char* names[6] = {"R", "G", "B", "A", "Z", "ZBack"};
  for (size_t c = 0; c < (layer.withZBack ? 6u : 5u); ++c) {
    const bool isHalf = c < 4 && layer.halfColour;
    fb.insert(names[c],
              Imf::DeepSlice(isHalf ? Imf::HALF : Imf::FLOAT,
                             reinterpret_cast<char*>(pointers[c].data() - before), sizeof(char*),
                             sizeof(char*) * size_t(width), isHalf ? sizeof(half) : sizeof(float)));
  }
  Imf::DeepScanLineOutputFile file(path.c_str(), header);
  file.setFrameBuffer(fb);
  file.writePixels(layer.dataWindow.max.y - layer.dataWindow.min.y + 1);
}

// A layer of a shot over dataWindow, tidy as renderers write them: about `fill` of its pixels
// hold 1-3 samples front to back that do not overlap, some HDR (colour above 1), about
// volumeShare of them volumes (ZBack > Z), depths in [1, 13).
inline LayerFile randomLayer(Imath::Box2i dataWindow, Imath::Box2i displayWindow, uint32_t seed,
                             double fill = 0.7, float volumeShare = 0.3f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> unit(0.0f, 1.0f);
  LayerFile layer;
  layer.dataWindow = dataWindow;
  layer.displayWindow = displayWindow;
  const size_t pixels = size_t(dataWindow.max.x - dataWindow.min.x + 1) *
                        size_t(dataWindow.max.y - dataWindow.min.y + 1);
  layer.pixels.resize(pixels);
  for (auto& list : layer.pixels) {
    if (unit(rng) >= fill) continue;
    const int n = 1 + int(rng() % 3);
    float z = 1.0f;
    for (int i = 0; i < n; ++i) {
      LayerSample s;
      s.a = unit(rng) < 0.2f ? 1.0f : 0.1f + 0.8f * unit(rng);
      const float hdr = unit(rng) < 0.1f ? 4.0f : 1.0f;
      s.r = s.a * unit(rng) * hdr;
      s.g = s.a * unit(rng);
      s.b = s.a * unit(rng);
      s.z = z + 0.01f + 2.0f * unit(rng);
      s.zBack = unit(rng) < volumeShare ? s.z + 2.0f * unit(rng) : s.z;
      z = s.zBack;
      list.push_back(s);
    }
  }
  return layer;
}

}  // namespace deepimage::test
