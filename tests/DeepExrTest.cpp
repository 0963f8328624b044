// Deep OpenEXR files: round trips, files other tools write (tiled, unsorted, missing or extra
// channels), and files that are broken or hostile, which must fail cleanly with the path.
#include <ImfChannelList.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepScanLineInputFile.h>
#include <ImfDeepScanLineOutputFile.h>
#include <ImfDeepTiledOutputFile.h>
#include <ImfHeader.h>
#include <ImfPartType.h>
#include <ImfRgbaFile.h>
#include <ImfTileDescription.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "CliRunner.h"
#include "DeepExrFiles.h"
#include "deepimage/Composite.h"
#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"

namespace {

namespace fs = std::filesystem;
using deepimage::DeepImage;
using deepimage::Fragment;

using Result = deepimage::test::CliResult;

Result run(const std::string& args) {
  return deepimage::test::runCli(args);
}

fs::path tempDir() {
  return deepimage::test::cliTempDir("deepexr");
}

// Random fragments, some pixels empty, some with equal depths, some with alpha 0.
DeepImage randomImage(int width, int height, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint64_t> offsets{0};
  std::vector<Fragment> frags;
  for (int p = 0; p < width * height; ++p) {
    const int n = int(rng() % 7);
    for (int i = 0; i < n; ++i) {
      const float depth = rng() % 5 == 0 ? 2.5f : 0.1f + float(rng() % 100000) * 0.001f;
      frags.push_back({uint32_t(rng()), depth});
    }
    offsets.push_back(frags.size());
  }
  return DeepImage(width, height, std::move(offsets), std::move(frags));
}

// What a premultiplied file can keep: colour under alpha 0 is gone.
DeepImage expectedAfterRoundTrip(DeepImage image) {
  std::vector<Fragment> frags = image.fragments();
  for (Fragment& f : frags)
    if ((f.rgba >> 24) == 0) f.rgba = 0;
  DeepImage e(image.width(), image.height(), image.offsets(), std::move(frags));
  e.sortPixels();
  return e;
}

// A deep file as another tool might write it: the named float channels, samples[pixel] holds
// each sample's channel values in that order, written as given (no sorting).
void writeRaw(const fs::path& path, int width, int height, const std::vector<std::string>& names,
              const std::vector<std::vector<std::vector<float>>>& samples, bool tiled,
              int originX = 0, int originY = 0) {
  const Imath::Box2i window({originX, originY}, {originX + width - 1, originY + height - 1});
  Imf::Header header(window, window);
  header.compression() = Imf::ZIPS_COMPRESSION;
  for (const std::string& n : names) header.channels().insert(n, Imf::FLOAT);
  const size_t pixels = size_t(width) * size_t(height);
  std::vector<unsigned> counts(pixels);
  std::vector<std::vector<float>> data(names.size());
  std::vector<std::vector<float*>> ptrs(names.size(), std::vector<float*>(pixels));
  for (size_t p = 0; p < pixels; ++p) {
    counts[p] = unsigned(samples[p].size());
    for (const auto& s : samples[p])
      for (size_t c = 0; c < names.size(); ++c) data[c].push_back(s[c]);
  }
  for (size_t c = 0; c < names.size(); ++c) {
    size_t at = 0;
    for (size_t p = 0; p < pixels; ++p) {
      ptrs[c][p] = data[c].data() + at;
      at += counts[p];
    }
  }
  // OpenEXR addresses pixels by data window coordinates: shift the bases by the origin.
  const ptrdiff_t origin = ptrdiff_t(originX) + ptrdiff_t(originY) * width;
  Imf::DeepFrameBuffer fb;
  fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(counts.data() - origin),
                                       sizeof(unsigned), sizeof(unsigned) * size_t(width)));
  for (size_t c = 0; c < names.size(); ++c)
    fb.insert(names[c],
              Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(ptrs[c].data() - origin),
                             sizeof(float*), sizeof(float*) * size_t(width), sizeof(float)));
  if (tiled) {
    header.setType(Imf::DEEPTILE);
    header.setTileDescription(Imf::TileDescription(16, 16, Imf::ONE_LEVEL));
    Imf::DeepTiledOutputFile file(path.c_str(), header);
    file.setFrameBuffer(fb);
    file.writeTiles(0, file.numXTiles(0) - 1, 0, file.numYTiles(0) - 1);
  } else {
    header.setType(Imf::DEEPSCANLINE);
    Imf::DeepScanLineOutputFile file(path.c_str(), header);
    file.setFrameBuffer(fb);
    file.writePixels(height);
  }
}

// Premultiplied R, G, B, A, Z of a fragment, for writeRaw.
std::vector<float> premultiplied(const Fragment& f) {
  const glm::vec4 c = deepimage::unpackSrgb8Alpha8(f.rgba);
  return {c.r * c.a, c.g * c.a, c.b * c.a, c.a, f.depth};
}

std::string readBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void writeBytes(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), std::streamsize(bytes.size()));
}

// readDeepExr on path must throw a FileError that names it (and nothing else, and not crash).
void expectFileError(const fs::path& path, const std::string& what = "") {
  try {
    deepimage::readDeepExr(path);
    ADD_FAILURE() << path << " was read";
  } catch (const deepimage::FileError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    if (!what.empty()) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  }
}

TEST(DeepExr, FloatRoundTripIsExact) {
  const fs::path path = tempDir() / "float.exr";
  const DeepImage image = randomImage(37, 23, 1);
  deepimage::writeDeepExr(path, image);
  deepimage::DeepReadReport report;
  const DeepImage back = deepimage::readDeepExr(path, &report);
  const DeepImage expected = expectedAfterRoundTrip(image);
  EXPECT_EQ(back.width(), 37);
  EXPECT_EQ(back.height(), 23);
  EXPECT_EQ(back.offsets(), expected.offsets());
  EXPECT_EQ(back.fragments(), expected.fragments());
  EXPECT_EQ(report.compression, "ZIPS");
  EXPECT_EQ(report.deepImageState, "sorted");  // equal depths exist
  EXPECT_TRUE(report.notes.empty());
  EXPECT_EQ(report.channels.size(), 6u);
}

// Premultiplying in float and dividing again gives back every byte exactly: all 256 x 255
// (colour, non-zero alpha) pairs go through a file.
TEST(DeepExr, PremultiplyIsExactForEveryByte) {
  const fs::path path = tempDir() / "bytes.exr";
  std::vector<uint64_t> offsets{0};
  std::vector<Fragment> frags;
  for (uint32_t a = 1; a < 256; ++a)
    for (uint32_t c = 0; c < 256; ++c) {
      frags.push_back({c | ((255 - c) << 8) | (((c * 7 + a) & 255) << 16) | (a << 24), 1.0f});
      offsets.push_back(frags.size());
    }
  const DeepImage image(256, 255, std::move(offsets), std::move(frags));
  deepimage::writeDeepExr(path, image);
  const DeepImage back = deepimage::readDeepExr(path);
  EXPECT_EQ(back.fragments(), image.fragments());
}

TEST(DeepExr, HalfRoundTripWithinOneStep) {
  const fs::path path = tempDir() / "half.exr";
  const DeepImage image = randomImage(31, 17, 2);
  deepimage::writeDeepExr(path, image, {.halfChannels = true});
  deepimage::DeepReadReport report;
  const DeepImage back = deepimage::readDeepExr(path, &report);
  EXPECT_NE(report.channels[0].find("half"), std::string::npos);
  const DeepImage expected = expectedAfterRoundTrip(image);
  ASSERT_EQ(back.offsets(), expected.offsets());
  for (size_t p = 0; p < back.pixelCount(); ++p) {
    const auto got = back.pixel(p);
    const auto want = expected.pixel(p);
    for (size_t i = 0; i < got.size(); ++i) {
      // Equal depths may swap when a colour changes by a step, so compare by depth only.
      EXPECT_EQ(got[i].depth, want[i].depth);
      if (i > 0 && got[i].depth == got[i - 1].depth) continue;
      if (i + 1 < got.size() && got[i].depth == got[i + 1].depth) continue;
      for (int shift = 0; shift < 32; shift += 8) {
        const int a = int((got[i].rgba >> shift) & 255);
        const int b = int((want[i].rgba >> shift) & 255);
        EXPECT_LE(std::abs(a - b), 1) << "pixel " << p << " byte " << shift / 8;
      }
    }
  }
}

TEST(DeepExr, TiledUnsortedFileIsReadAndSorted) {
  const fs::path path = tempDir() / "tiled.exr";
  const int width = 40, height = 30;
  const DeepImage image = randomImage(width, height, 3);
  std::vector<std::vector<std::vector<float>>> samples(image.pixelCount());
  for (size_t p = 0; p < image.pixelCount(); ++p) {
    const auto list = image.pixel(p);
    for (size_t i = list.size(); i-- > 0;) samples[p].push_back(premultiplied(list[i]));
  }
  writeRaw(path, width, height, {"R", "G", "B", "A", "Z"}, samples, true);
  deepimage::DeepReadReport report;
  const DeepImage back = deepimage::readDeepExr(path, &report);
  EXPECT_TRUE(report.tiled);
  EXPECT_EQ(report.deepImageState, "none");
  const DeepImage expected = expectedAfterRoundTrip(image);
  EXPECT_EQ(back.offsets(), expected.offsets());
  EXPECT_EQ(back.fragments(), expected.fragments());
}

TEST(DeepExr, OffsetDataWindowsAreRead) {
  const int width = 21, height = 19;
  const DeepImage image = randomImage(width, height, 9);
  std::vector<std::vector<std::vector<float>>> samples(image.pixelCount());
  for (size_t p = 0; p < image.pixelCount(); ++p)
    for (const Fragment& f : image.pixel(p)) samples[p].push_back(premultiplied(f));
  const DeepImage expected = expectedAfterRoundTrip(image);
  for (bool tiled : {false, true}) {
    SCOPED_TRACE(tiled);
    const fs::path path = tempDir() / "offset.exr";
    writeRaw(path, width, height, {"R", "G", "B", "A", "Z"}, samples, tiled, -5, 7);
    const DeepImage back = deepimage::readDeepExr(path);
    EXPECT_EQ(back.width(), width);
    EXPECT_EQ(back.offsets(), expected.offsets());
    EXPECT_EQ(back.fragments(), expected.fragments());
  }
}

TEST(DeepExr, DistinctDepthsAreTidy) {
  const fs::path path = tempDir() / "tidy.exr";
  deepimage::writeDeepExr(path,
                          DeepImage(2, 1, {0, 0, 2}, {{0xff0000ffu, 3.0f}, {0x80ff0000u, 1.0f}}));
  deepimage::DeepReadReport report;
  const DeepImage back = deepimage::readDeepExr(path, &report);
  EXPECT_EQ(report.deepImageState, "tidy");
  EXPECT_EQ(back.pixel(1)[0].depth, 1.0f);
}

TEST(DeepExr, MissingAlphaIsOpaqueAndExtraChannelsAreNoted) {
  const fs::path path = tempDir() / "noalpha.exr";
  // Two pixels: the far sample first, and an extra "id" channel.
  writeRaw(path, 2, 1, {"R", "G", "B", "Z", "id"},
           {{{0.0f, 0.0f, 1.0f, 5.0f, 7.0f}, {1.0f, 0.5f, 0.0f, 2.0f, 8.0f}}, {}}, false);
  deepimage::DeepReadReport report;
  const DeepImage back = deepimage::readDeepExr(path, &report);
  ASSERT_EQ(back.fragmentCount(), 2u);
  EXPECT_EQ(back.pixel(0)[0], (Fragment{deepimage::packSrgb8Alpha8({1.0f, 0.5f, 0.0f, 1.0f}), 2.0f}));
  EXPECT_EQ(back.pixel(0)[1], (Fragment{deepimage::packSrgb8Alpha8({0.0f, 0.0f, 1.0f, 1.0f}), 5.0f}));
  std::string notes;
  for (const auto& n : report.notes) notes += n + "\n";
  EXPECT_NE(notes.find("ignored channels: id"), std::string::npos) << notes;
  EXPECT_NE(notes.find("no A channel"), std::string::npos) << notes;
}

// Straight colour and alpha of a pixel's fragments composited front to back.
glm::vec4 flattenPixel(std::span<const Fragment> fragments) {
  glm::vec3 colour(0.0f);
  float alpha = 0.0f;
  for (const Fragment& f : fragments) {
    const glm::vec4 c = deepimage::unpackSrgb8Alpha8(f.rgba);
    colour += (1.0f - alpha) * c.a * glm::vec3(c);
    alpha += (1.0f - alpha) * c.a;
  }
  return {colour, alpha};
}

DeepImage readRawPixel(const std::string& name, const std::vector<std::vector<float>>& samples,
                       deepimage::DeepReadReport* report = nullptr) {
  const fs::path path = tempDir() / name;
  writeRaw(path, 1, 1, {"R", "G", "B", "A", "Z", "ZBack"}, {samples}, false);
  return deepimage::readDeepExr(path, report);
}

TEST(DeepExr, ALoneVolumeSampleIsOneFragmentAtItsFront) {
  deepimage::DeepReadReport report;
  const DeepImage back =
      readRawPixel("volume.exr", {{0.25f, 0.25f, 0.25f, 0.5f, 3.0f, 4.0f}}, &report);
  ASSERT_EQ(back.fragmentCount(), 1u);
  EXPECT_EQ(back.pixel(0)[0], (Fragment{deepimage::packSrgb8Alpha8({0.5f, 0.5f, 0.5f, 0.5f}), 3.0f}));
  ASSERT_EQ(report.notes.size(), 1u);
  EXPECT_NE(report.notes[0].find("1 volume samples"), std::string::npos) << report.notes[0];
}

TEST(DeepExr, AVolumeSplitByAPointSampleKeepsItsAlpha) {
  // [1, 3] with alpha 0.75 cut at 2 by an invisible point: two halves of alpha 0.5 each.
  const DeepImage back = readRawPixel(
      "split.exr", {{0.0f, 0.0f, 0.0f, 0.0f, 2.0f, 2.0f}, {0.6f, 0.6f, 0.6f, 0.75f, 1.0f, 3.0f}});
  ASSERT_EQ(back.fragmentCount(), 3u);
  const auto px = back.pixel(0);
  EXPECT_EQ(px[0].depth, 1.0f);
  EXPECT_EQ(px[1].depth, 2.0f);  // the point
  EXPECT_GT(px[2].depth, 2.0f);  // the back half, one float step behind the point
  EXPECT_LT(px[2].depth, 2.0001f);
  EXPECT_EQ(px[0].rgba >> 24, 128u);  // alpha 1 - 0.25^0.5 = 0.5
  EXPECT_EQ(px[2].rgba >> 24, 128u);
  EXPECT_NEAR(flattenPixel(px).a, 0.75f, 1.5f / 255.0f);
}

TEST(DeepExr, AnOpaquePointInsideAVolumeHidesItsBackPart) {
  // Grey volume [1, 3], alpha 0.75; an opaque red point at 2 and another at the front of a
  // second volume, which must stay in front of it.
  const DeepImage back = readRawPixel(
      "inside.exr", {{0.6f, 0.6f, 0.6f, 0.75f, 1.0f, 3.0f}, {1.0f, 0.0f, 0.0f, 1.0f, 2.0f, 2.0f}});
  const glm::vec4 flat = flattenPixel(back.pixel(0));
  // Front half: alpha 0.5, straight grey 0.8; then red through the remaining 0.5.
  EXPECT_NEAR(flat.r, 0.5f * 0.8f + 0.5f, 1.5f / 255.0f);
  EXPECT_NEAR(flat.g, 0.5f * 0.8f, 1.5f / 255.0f);
  EXPECT_NEAR(flat.a, 1.0f, 1e-6f);

  const DeepImage front = readRawPixel(
      "front.exr", {{0.0f, 0.0f, 0.5f, 0.5f, 1.0f, 2.0f}, {0.0f, 1.0f, 0.0f, 1.0f, 1.0f, 1.0f}});
  EXPECT_EQ(front.pixel(0)[0].rgba, deepimage::packSrgb8Alpha8({0.0f, 1.0f, 0.0f, 1.0f}));
}

TEST(DeepExr, CoincidentVolumeSamplesMergeByOpticalDepth) {
  // Two alpha 0.5 volumes over [1, 2], red and blue: alpha 0.75, and with equal optical depths
  // each contributes half the colour: premultiplied 0.375 each, straight 0.5.
  const DeepImage back = readRawPixel(
      "merge.exr", {{0.5f, 0.0f, 0.0f, 0.5f, 1.0f, 2.0f}, {0.0f, 0.0f, 0.5f, 0.5f, 1.0f, 2.0f}});
  ASSERT_EQ(back.fragmentCount(), 1u);
  EXPECT_EQ(back.pixel(0)[0], (Fragment{deepimage::packSrgb8Alpha8({0.5f, 0.0f, 0.5f, 0.75f}), 1.0f}));
}

TEST(DeepExr, OverlappingVolumesFlattenAsOneMedium) {
  // Two grey volumes [1, 3] and [2, 4], alpha 0.75 each: pieces [1,2], [2,3] (merged), [3,4]
  // of alpha 0.5, 0.75 and 0.5; total transmission 0.5 * 0.25 * 0.5.
  const DeepImage back = readRawPixel("overlap.exr", {{0.3f, 0.3f, 0.3f, 0.75f, 2.0f, 4.0f},
                                                      {0.6f, 0.6f, 0.6f, 0.75f, 1.0f, 3.0f}});
  ASSERT_EQ(back.fragmentCount(), 3u);
  const auto px = back.pixel(0);
  EXPECT_EQ(px[0].depth, 1.0f);
  EXPECT_EQ(px[1].depth, 2.0f);
  EXPECT_EQ(px[2].depth, 3.0f);
  EXPECT_NEAR(flattenPixel(px).a, 1.0f - 0.5f * 0.25f * 0.5f, 1.5f / 255.0f);
}

TEST(DeepExr, WhatStraightColourCannotHoldIsNoted) {
  deepimage::DeepReadReport report;
  const DeepImage back = readRawPixel(
      "lossy.exr", {{0.2f, 0.0f, 0.0f, 0.0f, 1.0f, 1.0f}, {0.9f, 0.1f, 0.1f, 0.5f, 2.0f, 2.0f}},
      &report);
  ASSERT_EQ(back.fragmentCount(), 2u);
  EXPECT_EQ(back.pixel(0)[0].rgba, 0u);  // emission has no straight colour
  EXPECT_EQ(back.pixel(0)[1].rgba & 0xffu, 255u);
  std::string notes;
  for (const auto& n : report.notes) notes += n + "\n";
  EXPECT_NE(notes.find("1 samples with colour but alpha 0"), std::string::npos) << notes;
  EXPECT_NE(notes.find("1 samples with colour above alpha"), std::string::npos) << notes;
}

TEST(DeepExr, MissingZNanAndNegativeDepthsAreErrors) {
  const fs::path dir = tempDir();
  writeRaw(dir / "noz.exr", 1, 1, {"R", "G", "B", "A"}, {{{0.f, 0.f, 0.f, 1.f}}}, false);
  expectFileError(dir / "noz.exr", "no Z channel");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  writeRaw(dir / "nan.exr", 3, 2, {"A", "Z"}, {{}, {}, {}, {}, {{1.f, 1.f}, {1.f, nan}}, {}},
           false);
  expectFileError(dir / "nan.exr", "pixel (1, 1) has a NaN depth");
  writeRaw(dir / "neg.exr", 2, 1, {"A", "Z"}, {{}, {{1.f, -2.f}}}, false);
  expectFileError(dir / "neg.exr", "pixel (1, 0) has a negative depth");
}

TEST(DeepExr, TruncatedFilesAreFileErrors) {
  const fs::path dir = tempDir();
  const fs::path good = dir / "good.exr";
  deepimage::writeDeepExr(good, randomImage(64, 48, 4));
  const std::string bytes = readBytes(good);
  ASSERT_GT(bytes.size(), 1000u);
  const fs::path bad = dir / "truncated.exr";
  for (size_t size : {size_t(0), size_t(3), size_t(8), size_t(40), size_t(200), bytes.size() / 4,
                      bytes.size() / 2, bytes.size() - 100, bytes.size() - 1}) {
    SCOPED_TRACE(size);
    writeBytes(bad, bytes.substr(0, size));
    expectFileError(bad);
  }
  expectFileError(dir / "does-not-exist.exr");
}

TEST(DeepExr, CorruptFilesNeverCrash) {
  const fs::path dir = tempDir();
  const fs::path good = dir / "good2.exr";
  deepimage::writeDeepExr(good, randomImage(32, 24, 5));
  const std::string bytes = readBytes(good);
  const fs::path bad = dir / "corrupt.exr";
  std::mt19937 rng(6);
  int failures = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::string b = bytes;
    const int flips = 1 + int(rng() % 8);
    for (int i = 0; i < flips; ++i) b[rng() % b.size()] = char(rng());
    writeBytes(bad, b);
    // Corruption inside sample values can still make a readable image; anything else must be
    // a FileError naming the file.
    try {
      const DeepImage image = deepimage::readDeepExr(bad);
      EXPECT_LE(image.fragmentCount(), deepimage::kDeepExrMaxSamples);
    } catch (const deepimage::FileError& e) {
      ++failures;
      EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
    }
  }
  EXPECT_GT(failures, 0);
}

// Overwrites the dataWindow attribute's box (xMin, yMin, xMax, yMax) in a written file.
void patchDataWindow(std::string& bytes, int xMax, int yMax) {
  const std::string tag("dataWindow\0box2i\0", 17);
  const size_t at = bytes.find(tag);
  ASSERT_NE(at, std::string::npos);
  const size_t box = at + tag.size() + 4;  // after the attribute's size
  std::memcpy(&bytes[box + 8], &xMax, 4);
  std::memcpy(&bytes[box + 12], &yMax, 4);
}

TEST(DeepExr, HugeDataWindowIsRefused) {
  const fs::path dir = tempDir();
  const fs::path good = dir / "small.exr";
  deepimage::writeDeepExr(good, randomImage(8, 8, 7));
  const fs::path bad = dir / "huge.exr";
  std::string bytes = readBytes(good);
  patchDataWindow(bytes, 1000000, 7);
  writeBytes(bad, bytes);
  expectFileError(bad);
  bytes = readBytes(good);
  patchDataWindow(bytes, 7, 1000000);
  writeBytes(bad, bytes);
  expectFileError(bad);
}

TEST(DeepExr, CliInfoAndFlatten) {
  const fs::path dir = tempDir();
  const fs::path file = dir / "cli.exr";
  const DeepImage image = randomImage(20, 10, 8);
  deepimage::writeDeepExr(file, image);
  Result r = run("info " + file.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("samples: " + std::to_string(image.fragmentCount())), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("20x10"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ZIPS"), std::string::npos) << r.output;

  const fs::path png = dir / "flat.png";
  r = run("flatten " + file.string() + " " + png.string() + " --background 0,0,0,1");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  // The resolve techniques' `over`, in float from the file's premultiplied samples (rounding
  // apart), then the PNG's 8 bits: within one step.
  const deepimage::Image flat = deepimage::readPng(png);
  const DeepImage sorted = expectedAfterRoundTrip(image);
  ASSERT_EQ(flat.pixels.size(), sorted.pixelCount());
  for (size_t p = 0; p < sorted.pixelCount(); ++p) {
    const glm::vec4 want = deepimage::compositeOver(sorted.pixel(p), {0.0f, 0.0f, 0.0f, 1.0f});
    // Opaque: the PNG holds each channel's sRGB code, which readPng decodes exactly; flatten
    // composites the file's float samples (rounding apart from the fragments'), so one code.
    for (int c = 0; c < 3; ++c)
      EXPECT_LE(std::abs(int(deepimage::encodeSrgb8(flat.pixels[p][c])) -
                         int(deepimage::encodeSrgb8(want[c]))),
                1)
          << "pixel " << p;
    EXPECT_NEAR(flat.pixels[p].a, std::clamp(want.a, 0.0f, 1.0f), 0.5f / 255.0f + 1e-6f);
  }

  const fs::path bad = dir / "bad.exr";
  writeBytes(bad, readBytes(file).substr(0, 300));
  const fs::path out = dir / "never.png";
  fs::remove(out);
  r = run("flatten " + bad.string() + " " + out.string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find(bad.string()), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  r = run("flatten " + file.string() + " " + out.string() + " --background 1,2");
  EXPECT_EQ(r.exitCode, 2) << r.output;
}

// ---- Data and display windows, float samples, merge (issue 25) ----

using deepimage::PixelWindow;
using deepimage::test::LayerFile;
using deepimage::test::LayerSample;

PixelWindow windowOf(const Imath::Box2i& b) {
  return {b.min.x, b.min.y, b.max.x, b.max.y};
}

Imath::Box2i box(int x0, int y0, int x1, int y1) {
  return Imath::Box2i(Imath::V2i(x0, y0), Imath::V2i(x1, y1));
}

std::pair<PixelWindow, PixelWindow> deepWindowsOf(const fs::path& path) {
  Imf::DeepScanLineInputFile file(path.c_str());
  return {windowOf(file.header().dataWindow()), windowOf(file.header().displayWindow())};
}

std::pair<PixelWindow, PixelWindow> flatWindowsOf(const fs::path& path) {
  Imf::RgbaInputFile file(path.c_str());
  return {windowOf(file.dataWindow()), windowOf(file.displayWindow())};
}

TEST(DeepExrWindows, ReadAndWriteKeepBothWindows) {
  const fs::path dir = tempDir();
  // Inside the display window, sticking out of it (negative origin), and disjoint from it.
  const std::pair<Imath::Box2i, Imath::Box2i> cases[] = {
      {box(5, 7, 24, 16), box(0, 0, 31, 23)},
      {box(-3, -2, 10, 5), box(0, 0, 7, 3)},
      {box(100, 200, 103, 201), box(0, 0, 15, 15)}};
  int i = 0;
  for (const auto& [data, display] : cases) {
    const fs::path in = dir / ("windows" + std::to_string(i) + ".exr");
    const fs::path out = dir / ("windows" + std::to_string(i++) + "-out.exr");
    deepimage::test::writeLayer(in, deepimage::test::randomLayer(data, display, 3));
    deepimage::DeepReadReport report;
    const DeepImage image = deepimage::readDeepExr(in, &report);
    EXPECT_EQ(image.dataWindow(), windowOf(data));
    EXPECT_EQ(image.displayWindow(), windowOf(display));
    EXPECT_EQ(report.dataWindow, windowOf(data));
    EXPECT_EQ(report.displayWindow, windowOf(display));
    deepimage::writeDeepExr(out, image);
    EXPECT_EQ(deepWindowsOf(out), std::pair(windowOf(data), windowOf(display)));
    const deepimage::DeepSamples samples = deepimage::readDeepExrSamples(in);
    EXPECT_EQ(samples.dataWindow, windowOf(data));
    EXPECT_EQ(samples.displayWindow, windowOf(display));
    deepimage::writeDeepExr(out, samples);
    EXPECT_EQ(deepWindowsOf(out), std::pair(windowOf(data), windowOf(display)));
  }
}

TEST(DeepExrWindows, RendersKeepDataWindowEqualToDisplayWindow) {
  const DeepImage image = randomImage(6, 4, 1);
  EXPECT_EQ(image.dataWindow(), PixelWindow::ofSize(6, 4));
  EXPECT_EQ(image.displayWindow(), PixelWindow::ofSize(6, 4));
  const fs::path file = tempDir() / "render-windows.exr";
  deepimage::writeDeepExr(file, image);
  EXPECT_EQ(deepWindowsOf(file), std::pair(PixelWindow{0, 0, 5, 3}, PixelWindow{0, 0, 5, 3}));
}

TEST(DeepExrSamples, HalfHdrColourIsReadAsTheFileHasIt) {
  LayerFile layer;
  layer.dataWindow = box(2, 3, 3, 3);
  layer.displayWindow = box(0, 0, 7, 7);
  // Colour far above 1 and above alpha (emission): fragments would clamp both.
  layer.pixels = {{{6.5f, 0.25f, 0.125f, 0.5f, 2.0f, 2.0f}, {3.0f, 2.0f, 1.0f, 0.0f, 1.0f, 1.0f}},
                  {}};
  const fs::path file = tempDir() / "hdr.exr";
  deepimage::test::writeLayer(file, layer);
  const deepimage::DeepSamples s = deepimage::readDeepExrSamples(file);
  EXPECT_TRUE(s.halfColour);
  ASSERT_EQ(s.samples.size(), 2u);
  EXPECT_EQ(s.samples[0].r, 6.5f);
  EXPECT_EQ(s.samples[0].a, 0.5f);
  EXPECT_EQ(s.samples[1].r, 3.0f);
  EXPECT_EQ(s.samples[1].a, 0.0f);
  // Flattened in float: the emissive sample in front adds its light, nothing is clamped.
  const glm::vec4 flat = deepimage::flattenSamples(s.pixel(0), glm::vec4(0.0f));
  EXPECT_FLOAT_EQ(flat.r, 3.0f + 6.5f);
  EXPECT_FLOAT_EQ(flat.a, 0.5f);
}

TEST(DeepExrMerge, InterleavesByDepthOverTheUnionOfDataWindows) {
  const fs::path dir = tempDir();
  LayerFile a, b;
  a.dataWindow = box(0, 0, 1, 0);
  a.displayWindow = box(0, 0, 9, 9);
  a.pixels = {{{0.1f, 0.1f, 0.1f, 0.5f, 3.0f, 3.0f}, {0.2f, 0.2f, 0.2f, 0.5f, 1.0f, 1.0f}},
              {{0.3f, 0.0f, 0.0f, 0.5f, 2.0f, 2.0f}}};
  b.dataWindow = box(1, 0, 2, 2);  // overlaps a at (1, 0) only
  b.displayWindow = box(0, 0, 11, 5);
  b.halfColour = false;
  b.pixels.resize(6);
  b.pixels[0] = {{0.0f, 0.4f, 0.0f, 0.5f, 2.0f, 2.0f}, {0.0f, 0.0f, 0.5f, 0.5f, 1.5f, 1.5f}};
  b.pixels[5] = {{0.0f, 0.0f, 0.25f, 0.25f, 4.0f, 4.0f}};
  deepimage::test::writeLayer(dir / "a.exr", a);
  deepimage::test::writeLayer(dir / "b.exr", b);
  const std::vector<deepimage::DeepSamples> in = {deepimage::readDeepExrSamples(dir / "a.exr"),
                                                  deepimage::readDeepExrSamples(dir / "b.exr")};
  const deepimage::DeepSamples m = deepimage::mergeDeep(in);
  EXPECT_EQ(m.dataWindow, (PixelWindow{0, 0, 2, 2}));
  EXPECT_EQ(m.displayWindow, (PixelWindow{0, 0, 11, 9}));
  EXPECT_FALSE(m.halfColour);  // b is float
  ASSERT_EQ(m.pixelCount(), 9u);
  // (0, 0): a's two samples, sorted.
  ASSERT_EQ(m.pixel(0).size(), 2u);
  EXPECT_EQ(m.pixel(0)[0].front, 1.0f);
  EXPECT_EQ(m.pixel(0)[1].front, 3.0f);
  // (1, 0): a at 2.0 and b at 1.5 and 2.0: the two at 2.0 merge into one (alpha 1 - 0.5^2).
  const auto p1 = m.pixel(1);
  ASSERT_EQ(p1.size(), 2u);
  EXPECT_EQ(p1[0].front, 1.5f);
  EXPECT_EQ(p1[1].front, 2.0f);
  EXPECT_NEAR(p1[1].a, 0.75f, 1e-6f);
  EXPECT_NEAR(p1[1].r, 0.225f, 1e-3f);  // each colour weighted by its optical depth / alpha
  EXPECT_NEAR(p1[1].g, 0.3f, 1e-6f);
  // (0, 1) lies in neither file's data window; (2, 2) is b's last pixel.
  EXPECT_TRUE(m.pixel(3).empty());
  ASSERT_EQ(m.pixel(8).size(), 1u);
  EXPECT_EQ(m.pixel(8)[0].b, 0.25f);

  // Written, the merge keeps its windows and is tidy.
  deepimage::writeDeepExr(dir / "m.exr", m);
  EXPECT_EQ(deepWindowsOf(dir / "m.exr"), std::pair(m.dataWindow, m.displayWindow));
  deepimage::DeepReadReport report;
  deepimage::readDeepExrSamples(dir / "m.exr", &report);
  EXPECT_EQ(report.deepImageState, "tidy");
}

TEST(DeepExrMerge, OverlappingVolumesFromTwoFilesSplitAndFlattenAsOneMedium) {
  deepimage::DeepSamples a, b;
  a.dataWindow = a.displayWindow = b.dataWindow = b.displayWindow = PixelWindow::ofSize(1, 1);
  a.offsets = b.offsets = {0, 1};
  a.samples = {{1.0f, 3.0f, 0.25f, 0.25f, 0.25f, 0.5f}};
  b.samples = {{2.0f, 4.0f, 0.0f, 0.3f, 0.0f, 0.6f}};
  const deepimage::DeepSamples m = deepimage::mergeDeep(std::vector{a, b});
  // Bounds 1, 2, 3, 4: three pieces, the middle one both volumes merged.
  ASSERT_EQ(m.samples.size(), 3u);
  EXPECT_EQ(m.samples[0].front, 1.0f);
  EXPECT_EQ(m.samples[1].front, 2.0f);
  EXPECT_EQ(m.samples[2].front, 3.0f);
  const glm::vec4 flat = deepimage::flattenSamples(m.pixel(0), glm::vec4(0.0f));
  // Flattening the two files without merging splits the same way: the same pixel.
  std::vector<deepimage::DeepSample> both = {a.samples[0], b.samples[0]};
  const glm::vec4 direct = deepimage::flattenSamples(both, glm::vec4(0.0f));
  for (int c = 0; c < 4; ++c) EXPECT_NEAR(flat[c], direct[c], 1e-6f) << c;
  EXPECT_NEAR(flat.a, 1.0f - 0.5f * 0.4f, 1e-6f);
}

TEST(DeepExrMerge, FilesWithoutSamplesAddOnlyTheirWindows) {
  const fs::path dir = tempDir();
  LayerFile empty, away;
  empty.dataWindow = box(4, 4, 4, 4);  // the smallest data window, with no samples
  empty.displayWindow = box(0, 0, 7, 7);
  empty.pixels.resize(1);
  away = deepimage::test::randomLayer(box(-6, -6, -5, -5), box(0, 0, 7, 7), 9, 1.0);
  deepimage::test::writeLayer(dir / "empty.exr", empty);
  deepimage::test::writeLayer(dir / "away.exr", away);
  const deepimage::DeepSamples e = deepimage::readDeepExrSamples(dir / "empty.exr");
  EXPECT_EQ(e.samples.size(), 0u);
  const deepimage::DeepSamples m =
      deepimage::mergeDeep(std::vector{e, deepimage::readDeepExrSamples(dir / "away.exr")});
  EXPECT_EQ(m.dataWindow, (PixelWindow{-6, -6, 4, 4}));
  EXPECT_EQ(m.pixel(m.pixelCount() - 1).size(), 0u);
  EXPECT_GT(m.pixel(0).size(), 0u);
  const Result r = run("merge " + (dir / "empty.exr").string() + " " +
                       (dir / "empty.exr").string() + " -q -o " + (dir / "e2.exr").string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(deepWindowsOf(dir / "e2.exr"),
            std::pair(PixelWindow{4, 4, 4, 4}, PixelWindow{0, 0, 7, 7}));
}

TEST(DeepExrCli, InfoPrintsBothWindowsAndFlattenKeepsThem) {
  const fs::path dir = tempDir();
  const fs::path file = dir / "layer.exr";
  deepimage::test::writeLayer(file,
                              deepimage::test::randomLayer(box(3, 2, 12, 6), box(0, 0, 15, 9), 4));
  Result r = run("info " + file.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("data window: (3,2)-(12,6) 10x5"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("display window: (0,0)-(15,9) 16x10"), std::string::npos) << r.output;

  const fs::path exr = dir / "layer-flat.exr", png = dir / "layer-flat.png";
  r = run("flatten " + file.string() + " " + exr.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_EQ(flatWindowsOf(exr), std::pair(PixelWindow{3, 2, 12, 6}, PixelWindow{0, 0, 15, 9}));
  r = run("flatten " + file.string() + " " + png.string() + " --background 0,0,1,1");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  // The PNG is the display window: background outside the data window, the pixels inside it.
  const deepimage::Image flat = deepimage::readPng(png);
  ASSERT_EQ(flat.width, 16);
  ASSERT_EQ(flat.height, 10);
  EXPECT_EQ(flat.at(0, 0), glm::vec4(0.0f, 0.0f, 1.0f, 1.0f));
  EXPECT_EQ(flat.at(13, 7), glm::vec4(0.0f, 0.0f, 1.0f, 1.0f));
  // Where the file has samples the PNG shows them (its 8-bit encoding is PngIO's business);
  // where it has none, the background.
  const deepimage::DeepSamples s = deepimage::readDeepExrSamples(file);
  const glm::vec4 blue(0.0f, 0.0f, 1.0f, 1.0f);
  int covered = 0;
  for (int y = 2; y <= 6; ++y)
    for (int x = 3; x <= 12; ++x) {
      const bool empty = s.pixel(size_t(y - 2) * 10 + size_t(x - 3)).empty();
      if (empty) {
        EXPECT_EQ(flat.at(x, y), blue) << x << "," << y;
      }
      covered += !empty && flat.at(x, y) != blue;
    }
  EXPECT_GT(covered, 10);
  // The EXR holds the float flattening of each pixel at its own coordinates.
  Imf::RgbaInputFile in(exr.c_str());
  std::vector<Imf::Rgba> px(50);
  in.setFrameBuffer(px.data() - 3 - 2 * 10, 1, 10);
  in.readPixels(2, 6);
  for (size_t p = 0; p < 50; ++p) {
    const glm::vec4 want = deepimage::flattenSamples(s.pixel(p), glm::vec4(0.0f));
    EXPECT_NEAR(float(px[p].r), want.r, std::abs(want.r) / 1024.0f + 1e-6f) << p;
    EXPECT_NEAR(float(px[p].a), want.a, want.a / 1024.0f + 1e-6f) << p;
  }
}

TEST(DeepExrCli, MergeWritesHalfWhenTheInputsAreAndFloatWhenAsked) {
  const fs::path dir = tempDir();
  const fs::path a = dir / "ha.exr", b = dir / "hb.exr";
  deepimage::test::writeLayer(a, deepimage::test::randomLayer(box(0, 0, 7, 7), box(0, 0, 9, 9), 5));
  deepimage::test::writeLayer(b, deepimage::test::randomLayer(box(2, 2, 9, 9), box(0, 0, 9, 9), 6));
  const fs::path half = dir / "merged-half.exr", full = dir / "merged-float.exr";
  Result r = run("merge " + a.string() + " " + b.string() + " -q -o " + half.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("half colour"), std::string::npos) << r.output;
  r = run("merge " + a.string() + " " + b.string() + " --float -q -o " + full.string());
  ASSERT_EQ(r.exitCode, 0) << r.output;
  deepimage::DeepReadReport hr, fr;
  const deepimage::DeepSamples hs = deepimage::readDeepExrSamples(half, &hr);
  const deepimage::DeepSamples fs2 = deepimage::readDeepExrSamples(full, &fr);
  EXPECT_TRUE(hr.halfColour);
  EXPECT_FALSE(fr.halfColour);
  EXPECT_EQ(hr.deepImageState, "tidy");
  EXPECT_EQ(hs.dataWindow, (PixelWindow{0, 0, 9, 9}));
  ASSERT_EQ(hs.samples.size(), fs2.samples.size());
  for (size_t i = 0; i < hs.samples.size(); ++i) {
    EXPECT_EQ(hs.samples[i].front, fs2.samples[i].front);
    EXPECT_NEAR(hs.samples[i].r, fs2.samples[i].r, std::abs(fs2.samples[i].r) / 1024.0f + 1e-7f);
  }
  // Bad inputs: a clear error naming the file, exit 2, nothing written.
  const fs::path never = dir / "never.exr";
  r = run("merge " + a.string() + " " + (dir / "missing.exr").string() + " -q -o " +
          never.string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("missing.exr"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(never));
  r = run("merge " + a.string() + " -q -o " + (dir / "x.png").string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  r = run("merge " + a.string() + " -q -o " + a.string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
}

// Issue 15, item 4: a read that needs more than the budget is refused before allocating.
TEST(DeepExrLimits, ReadsBeyondTheMemoryBudgetAreRefused) {
  const fs::path dir = tempDir();
  const fs::path file = dir / "budget.exr";
  deepimage::test::writeLayer(
      file, deepimage::test::randomLayer(box(0, 0, 63, 63), box(0, 0, 63, 63), 7, 1.0));
  deepimage::DeepReadOptions small;
  small.maxMemoryBytes = 16 << 10;  // 16 KiB: less than the offsets alone
  try {
    deepimage::readDeepExr(file, nullptr, small);
    ADD_FAILURE() << "no error";
  } catch (const deepimage::FileError& e) {
    EXPECT_NE(std::string(e.what()).find("memory budget"), std::string::npos) << e.what();
  }
  EXPECT_THROW(deepimage::readDeepExrSamples(file, nullptr, small), deepimage::FileError);
  // The counts need no per-sample memory: they read under any budget.
  uint64_t rows = 0;
  deepimage::readDeepExrCounts(
      file, [&](int, std::span<const uint32_t>) { ++rows; }, nullptr, small);
  EXPECT_EQ(rows, 64u);
  const Result r =
      run("flatten " + file.string() + " " + (dir / "b.exr").string() + " --max-memory 16K -q");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("--max-memory"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(file.string()), std::string::npos) << r.output;
}

// Issue 15, item 3: the offsets grew by one band at a time (quadratic in the pixel count), so
// a 4096x4096 file of empty pixels took 12.5 s, 4096x1024 well under a second. Read linearly,
// four times the pixels take about four times as long.
void writeEmptyDeepFile(const fs::path& file, int width, int height) {
  deepimage::writeDeepExr(
      file,
      DeepImage(width, height, std::vector<uint64_t>(size_t(width) * size_t(height) + 1, 0), {}));
}

double secondsToRead(const fs::path& file) {
  const auto start = std::chrono::steady_clock::now();
  const DeepImage image = deepimage::readDeepExr(file);
  EXPECT_EQ(image.fragmentCount(), 0u);
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

TEST(DeepExrLimits, ReadingIsLinearInThePixelCount) {
  const fs::path small = tempDir() / "empty4kx1k.exr", big = tempDir() / "empty4k.exr";
  writeEmptyDeepFile(small, 4096, 1024);
  writeEmptyDeepFile(big, 4096, 4096);
  const double a = secondsToRead(small);
  const double b = secondsToRead(big);
  EXPECT_LT(b, 8.0 * a + 0.5) << "4096x1024: " << a << " s, 4096x4096: " << b << " s";
}

}  // namespace
