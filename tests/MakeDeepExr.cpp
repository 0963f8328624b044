// make_deep_exr: writes large deep OpenEXR files with OpenEXR directly, for measuring the
// reader (docs/BENCHMARKS.md): WIDTH x HEIGHT pixels of N point samples each (0 for a file of
// empty pixels), channels Z, or half R, G, B, A and float Z with "rgba". Written a row at a
// time, so a file of 500M samples needs little memory. Not a test: built beside them.
//   make_deep_exr OUT.exr WIDTH HEIGHT N [rgba]
#include <ImfChannelList.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepScanLineOutputFile.h>
#include <ImfHeader.h>
#include <ImfPartType.h>
#include <half.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: make_deep_exr OUT.exr WIDTH HEIGHT SAMPLES_PER_PIXEL [rgba]\n");
    return 2;
  }
  const int width = std::atoi(argv[2]);
  const int height = std::atoi(argv[3]);
  const unsigned n = unsigned(std::atoi(argv[4]));
  const bool rgba = argc > 5 && std::string(argv[5]) == "rgba";
  Imf::Header header(width, height);
  header.compression() = Imf::ZIPS_COMPRESSION;
  header.setType(Imf::DEEPSCANLINE);
  if (rgba)
    for (const char* c : {"R", "G", "B", "A"}) header.channels().insert(c, Imf::HALF);
  header.channels().insert("Z", Imf::FLOAT);
  Imf::DeepScanLineOutputFile file(argv[1], header);

  const size_t w = size_t(width);
  std::vector<unsigned> counts(w, n);
  std::vector<float> z(w * n);
  for (size_t i = 0; i < z.size(); ++i) z[i] = 1.0f + float(i % n);
  std::vector<half> colour(w * n, half(0.1f));
  std::vector<float*> zPointers(w);
  std::vector<half*> colourPointers(w);
  for (size_t x = 0; x < w; ++x) {
    zPointers[x] = z.data() + x * n;
    colourPointers[x] = colour.data() + x * n;
  }
  for (int y = 0; y < height; ++y) {
    // The same row's buffers for every row: a y stride of 0.
    Imf::DeepFrameBuffer fb;
    fb.insertSampleCountSlice(
        Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts.data()), sizeof(unsigned), 0));
    fb.insert("Z", Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(zPointers.data()),
                                  sizeof(float*), 0, sizeof(float)));
    if (rgba)
      for (const char* c : {"R", "G", "B", "A"})
        fb.insert(c, Imf::DeepSlice(Imf::HALF, reinterpret_cast<char*>(colourPointers.data()),
                                    sizeof(half*), 0, sizeof(half)));
    file.setFrameBuffer(fb);
    file.writePixels(1);
  }
  std::printf("wrote %s: %dx%d, %llu samples\n", argv[1], width, height,
              static_cast<unsigned long long>(w * size_t(height) * n));
  return 0;
}
