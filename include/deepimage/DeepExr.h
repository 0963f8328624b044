#pragma once
// Deep OpenEXR files: a DeepImage as a deep scanline file, and any deep scanline or deep tiled
// file back as a DeepImage. OpenEXR deep samples are premultiplied; Fragments are straight, so
// colour is multiplied by alpha on the way out and divided on the way in.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "deepimage/DeepImage.h"

namespace deepimage {

struct DeepExrOptions {
  // R, G, B, A as 16-bit halves instead of 32-bit floats; Z and ZBack are always float, since
  // halves cannot tell depths apart finely enough to keep the sample order.
  bool halfChannels = false;
};

// Writes a deep scanline OpenEXR file (ZIPS): channels R, G, B, A (premultiplied), Z and
// ZBack (= Z: fragments are point samples), each pixel's samples front to back, and a
// deepImageState of tidy, or sorted when a pixel holds two samples at the same depth. The file
// appears whole or not at all. Throws FileError naming the path.
void writeDeepExr(const std::filesystem::path& path, const DeepImage& image,
                  DeepExrOptions options = {});

// What reading a file found beyond the pixels: its header, for `deepimage info`, and notes on
// anything the reader changed or dropped (extra channels, split volume samples).
struct DeepReadReport {
  std::vector<std::string> notes;
  std::vector<std::string> channels;  // every channel in the file, with its type ("R (half)")
  std::string compression;
  std::string deepImageState;  // "messy", "sorted", "non-overlapping", "tidy" or "none"
  bool tiled = false;
};

// Limits that keep a hostile header from making the reader allocate without bound.
inline constexpr int kDeepExrMaxDimension = 16384;
inline constexpr uint64_t kDeepExrMaxSamples = uint64_t(1) << 31;

// Reads a deep scanline or deep tiled OpenEXR file (level 0 of a tiled one) with its samples
// in any order; returns them sorted front to back. R, G, B, A are taken as premultiplied and
// made straight RGBA8 (alpha 0 gives colour 0); a missing A means opaque; Z is required;
// other channels are ignored with a note. Volume samples (ZBack > Z) are split and merged by
// OpenEXR's rules until none overlap, each piece a fragment at its front depth, so flattening
// the result is OpenEXR's flattening (a note counts them). Truncated, corrupt or hostile files,
// NaN or negative depths throw FileError naming the path.
DeepImage readDeepExr(const std::filesystem::path& path, DeepReadReport* report = nullptr);

}  // namespace deepimage
