// Reading deep OpenEXR files into a DeepImage. Files come from anywhere, so nothing in a header
// is trusted: the size is capped, the sample counts are read (a band at a time) and summed
// before any per-sample memory is allocated, and every OpenEXR exception becomes a FileError.
#include <ImfChannelList.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepImageStateAttribute.h>
#include <ImfDeepScanLineInputPart.h>
#include <ImfDeepTiledInputPart.h>
#include <ImfHeader.h>
#include <ImfMultiPartInputFile.h>
#include <ImfPartType.h>
#include <ImfTileDescription.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"
#include "io/ExrThreads.h"
#include "io/VolumeSamples.h"

namespace deepimage {
namespace {

// Deflate expands at most about 1032:1 and RLE 64:1 (deep files allow no other compression),
// so a file cannot hold more sample bytes than this many times its size. Counts that claim
// more are lies, refused before they cost memory.
constexpr uint64_t kMaxExpansion = 2048;
// Scanline bands grow to about this many samples, bounding the temporary channel buffers.
constexpr uint64_t kBandSamples = uint64_t(1) << 24;

std::string compressionName(Imf::Compression c) {
  switch (c) {
    case Imf::NO_COMPRESSION: return "none";
    case Imf::RLE_COMPRESSION: return "RLE";
    case Imf::ZIPS_COMPRESSION: return "ZIPS";
    case Imf::ZIP_COMPRESSION: return "ZIP";
    case Imf::PIZ_COMPRESSION: return "PIZ";
    case Imf::PXR24_COMPRESSION: return "PXR24";
    case Imf::B44_COMPRESSION: return "B44";
    case Imf::B44A_COMPRESSION: return "B44A";
    case Imf::DWAA_COMPRESSION: return "DWAA";
    case Imf::DWAB_COMPRESSION: return "DWAB";
    default: return "unknown (" + std::to_string(int(c)) + ")";
  }
}

std::string stateName(Imf::DeepImageState s) {
  switch (s) {
    case Imf::DIS_MESSY: return "messy";
    case Imf::DIS_SORTED: return "sorted";
    case Imf::DIS_NON_OVERLAPPING: return "non-overlapping";
    case Imf::DIS_TIDY: return "tidy";
    default: return "unknown";
  }
}

std::string typeName(Imf::PixelType t) {
  switch (t) {
    case Imf::UINT: return "uint";
    case Imf::HALF: return "half";
    case Imf::FLOAT: return "float";
    default: return "unknown";
  }
}

size_t typeSize(Imf::PixelType t) {
  return t == Imf::HALF ? 2 : 4;
}

// Alpha to 8 bits; NaN reads as 0 so nothing undefined reaches the conversion.
uint32_t quantize(float v) {
  if (!(v > 0.0f)) return 0;
  if (v >= 1.0f) return 255;
  return uint32_t(v * 255.0f + 0.5f);
}

// A linear premultiplied sample as a straight sRGB8_ALPHA8 fragment: colour divided by alpha,
// then sRGB-encoded as packSrgb8Alpha8 does (alpha 0 gives colour 0).
// Fragments hold straight RGBA8: counted here is what that cannot keep, for the report.
struct StraightLosses {
  uint64_t emissive = 0;  // colour with alpha 0 (additive light) reads as colour 0
  uint64_t clamped = 0;   // colour above alpha, or alpha above 1, clamps to 1
};

Fragment straightFragment(float r, float g, float b, float alpha, float depth,
                          StraightLosses& losses) {
  uint32_t rgba = quantize(alpha) << 24;
  if (alpha > 0.0f) {
    rgba |= encodeSrgb8(r / alpha) | encodeSrgb8(g / alpha) << 8 | encodeSrgb8(b / alpha) << 16;
    if (alpha > 1.0f || r > alpha || g > alpha || b > alpha) ++losses.clamped;
  } else if (r > 0.0f || g > 0.0f || b > 0.0f) {
    ++losses.emissive;
  }
  return Fragment{rgba, depth};
}

// Swaps in new fragment lists for some pixels (in increasing pixel order), moving the rest.
void replacePixels(std::vector<uint64_t>& offsets, std::vector<Fragment>& fragments,
                   const std::vector<std::pair<size_t, std::vector<Fragment>>>& replaced) {
  uint64_t total = fragments.size();
  for (const auto& [p, list] : replaced)
    total = total - (offsets[p + 1] - offsets[p]) + list.size();
  std::vector<Fragment> out;
  out.reserve(size_t(total));
  std::vector<uint64_t> newOffsets(offsets.size(), 0);
  size_t next = 0;
  for (size_t p = 0; p + 1 < offsets.size(); ++p) {
    if (next < replaced.size() && replaced[next].first == p) {
      out.insert(out.end(), replaced[next].second.begin(), replaced[next].second.end());
      ++next;
    } else {
      out.insert(out.end(), fragments.begin() + ptrdiff_t(offsets[p]),
                 fragments.begin() + ptrdiff_t(offsets[p + 1]));
    }
    newOffsets[p + 1] = out.size();
  }
  offsets = std::move(newOffsets);
  fragments = std::move(out);
}

// The deep part being read, scanline or tiled, as rows of pixels read a band at a time.
class DeepSource {
 public:
  virtual ~DeepSource() = default;
  virtual void setFrameBuffer(const Imf::DeepFrameBuffer& fb) = 0;
  virtual void readCounts(int y0, int y1) = 0;
  virtual void readPixels(int y0, int y1) = 0;
  // The row a band starting at y must end at or after (a tile boundary for tiled files).
  virtual int minimumBandEnd(int y) const = 0;
};

class ScanLineSource : public DeepSource {
 public:
  explicit ScanLineSource(Imf::MultiPartInputFile& file) : mPart(file, 0) {}
  void setFrameBuffer(const Imf::DeepFrameBuffer& fb) override { mPart.setFrameBuffer(fb); }
  void readCounts(int y0, int y1) override { mPart.readPixelSampleCounts(y0, y1 - 1); }
  void readPixels(int y0, int y1) override { mPart.readPixels(y0, y1 - 1); }
  int minimumBandEnd(int y) const override { return y + 1; }

 private:
  Imf::DeepScanLineInputPart mPart;
};

class TiledSource : public DeepSource {
 public:
  TiledSource(Imf::MultiPartInputFile& file, int minY)
      : mPart(file, 0), mMinY(minY), mTileHeight(int(mPart.tileYSize())) {}
  void setFrameBuffer(const Imf::DeepFrameBuffer& fb) override { mPart.setFrameBuffer(fb); }
  void readCounts(int y0, int y1) override {
    mPart.readPixelSampleCounts(0, mPart.numXTiles(0) - 1, tileOf(y0), tileOf(y1 - 1), 0, 0);
  }
  void readPixels(int y0, int y1) override {
    mPart.readTiles(0, mPart.numXTiles(0) - 1, tileOf(y0), tileOf(y1 - 1), 0, 0);
  }
  int minimumBandEnd(int y) const override { return mMinY + (tileOf(y) + 1) * mTileHeight; }

 private:
  int tileOf(int y) const { return (y - mMinY) / mTileHeight; }
  Imf::DeepTiledInputPart mPart;
  int mMinY;
  int mTileHeight;
};

// A slice whose pixel (x, y) (data window coordinates) is element (x - minX) + (y - y0) * w of
// data: OpenEXR addresses base + x * xStride + y * yStride.
char* sliceBase(void* data, size_t elementSize, int minX, int y0, size_t w) {
  return static_cast<char*>(data) -
         (ptrdiff_t(minX) + ptrdiff_t(y0) * ptrdiff_t(w)) * ptrdiff_t(elementSize);
}

// OpenEXR 3.1 allocates each header attribute at the size the file declares before reading
// it, so a few corrupt bytes can ask for gigabytes (found by fuzz/DeepExrFuzzer.cpp). Walk
// the headers first and refuse any attribute larger than the file itself.
void checkHeaderSizes(const std::filesystem::path& path, uintmax_t fileSize) {
  const std::string where = path.string();
  std::ifstream in(path, std::ios::binary);
  // Headers are small; 1 MiB covers any real one and bounds this scan.
  std::vector<char> bytes(size_t(std::min<uintmax_t>(fileSize, 1 << 20)));
  in.read(bytes.data(), std::streamsize(bytes.size()));
  bytes.resize(size_t(in.gcount()));
  if (bytes.size() < 8) throw FileError(where, "too short to be an OpenEXR file");
  uint32_t version = 0;
  std::memcpy(&version, bytes.data() + 4, 4);
  const bool multipart = (version & 0x1000u) != 0;
  size_t at = 8;
  // Names and types longer than the format allows are read differently by OpenEXR (it stops
  // at the limit), so this scan and the real parse would part ways: refuse them.
  const size_t maxName = (version & 0x400u) ? 255 : 31;
  auto cString = [&](std::string& out) {
    const auto end = std::find(bytes.begin() + std::ptrdiff_t(at), bytes.end(), '\0');
    if (end == bytes.end()) return false;
    if (size_t(end - bytes.begin()) - at > maxName)
      throw FileError(
          where, "malformed header: a name longer than " + std::to_string(maxName) + " characters");
    out.assign(bytes.begin() + std::ptrdiff_t(at), end);
    at = size_t(end - bytes.begin()) + 1;
    return true;
  };
  for (int headers = 0; headers < 1024; ++headers) {
    std::string name, type;
    for (;;) {
      if (!cString(name)) return;  // beyond the scanned prefix: OpenEXR will judge the rest
      if (name.empty()) break;     // end of this header
      if (!cString(type) || at + 4 > bytes.size()) return;
      int32_t size = 0;
      std::memcpy(&size, bytes.data() + at, 4);
      at += 4;
      if (size < 0 || uintmax_t(size) > fileSize - std::min<uintmax_t>(fileSize, at))
        throw FileError(where, "header attribute '" + name + "' claims " + std::to_string(size) +
                                   " bytes, more than the file holds (" + std::to_string(fileSize) +
                                   " bytes): corrupt");
      // Fixed-size types are read at their own size whatever the file declares.
      static const std::pair<const char*, int32_t> kFixed[] = {
          {"int", 4},       {"float", 4},          {"double", 8},
          {"box2i", 16},    {"box2f", 16},         {"v2i", 8},
          {"v2f", 8},       {"v2d", 16},           {"v3i", 12},
          {"v3f", 12},      {"v3d", 24},           {"compression", 1},
          {"lineOrder", 1}, {"tiledesc", 9},       {"chromaticities", 32},
          {"m33f", 36},     {"m44f", 64},          {"m33d", 72},
          {"m44d", 128},    {"keycode", 28},       {"timecode", 8},
          {"rational", 8},  {"deepImageState", 1}, {"envmap", 1}};
      for (const auto& [fixedType, fixedSize] : kFixed)
        if (type == fixedType && size != fixedSize)
          throw FileError(where, "header attribute '" + name + "' of type " + type + " has " +
                                     std::to_string(size) + " bytes, not " +
                                     std::to_string(fixedSize) + ": corrupt");
      if (type == "chlist" && at + size_t(size) <= bytes.size()) {
        // OpenEXR reads channel names until an empty one, past the declared size if need be,
        // and then misreads everything after it: the list must end inside its attribute.
        size_t c = at;
        const size_t end = at + size_t(size);
        bool terminated = false;
        while (c < end) {
          if (bytes[c] == '\0') {
            terminated = c + 1 == end;
            break;
          }
          const auto nul = std::find(bytes.begin() + std::ptrdiff_t(c),
                                     bytes.begin() + std::ptrdiff_t(end), '\0');
          if (nul == bytes.begin() + std::ptrdiff_t(end)) break;
          c = size_t(nul - bytes.begin()) + 1 + 16;  // type, pLinear + reserved, x/y sampling
        }
        if (!terminated)
          throw FileError(where, "the channel list attribute '" + name + "' is malformed");
      }
      at += size_t(size);
      if (at > bytes.size()) return;
    }
    // A multi-part file ends its list of headers with an empty one.
    if (!multipart || at >= bytes.size() || bytes[at] == '\0') return;
  }
}

DeepImage readFile(const std::filesystem::path& path, DeepReadReport& report) {
  const std::string where = path.string();
  std::error_code ec;
  const uintmax_t fileSize = std::filesystem::file_size(path, ec);
  if (ec) throw FileError(where, "cannot read: " + ec.message());
  checkHeaderSizes(path, fileSize);

  io::useExrThreads();
  Imf::MultiPartInputFile file(path.c_str());
  if (file.parts() < 1) throw FileError(where, "no image parts");
  const Imf::Header& header = file.header(0);
  if (file.parts() > 1)
    report.notes.push_back("the file has " + std::to_string(file.parts()) +
                           " parts; only the first was read");
  const std::string type = header.hasType() ? header.type() : std::string("scanlineimage");
  if (type != Imf::DEEPSCANLINE && type != Imf::DEEPTILE)
    throw FileError(where, "not a deep OpenEXR image (its type is " + type + ")");
  report.tiled = type == Imf::DEEPTILE;
  report.compression = compressionName(header.compression());
  const auto* state = header.findTypedAttribute<Imf::DeepImageStateAttribute>("deepImageState");
  report.deepImageState = state ? stateName(state->value()) : "none";

  const Imath::Box2i dw = header.dataWindow();
  const int64_t w64 = int64_t(dw.max.x) - dw.min.x + 1;
  const int64_t h64 = int64_t(dw.max.y) - dw.min.y + 1;
  if (w64 < 1 || h64 < 1 || w64 > kDeepExrMaxDimension || h64 > kDeepExrMaxDimension)
    throw FileError(where, "data window of " + std::to_string(w64) + "x" + std::to_string(h64) +
                               " pixels is outside 1.." + std::to_string(kDeepExrMaxDimension) +
                               " on a side");
  const int width = int(w64);
  const int height = int(h64);
  const size_t w = size_t(width);
  if (header.displayWindow() != dw)
    report.notes.push_back(
        "the display window differs from the data window; the image is "
        "the data window");

  // The channels a Fragment holds; the rest are ignored, but their bytes still count toward
  // what the file must contain.
  enum { R, G, B, A, Z, ZBack, kChannels };
  const char* names[kChannels] = {"R", "G", "B", "A", "Z", "ZBack"};
  bool present[kChannels] = {};
  uint64_t bytesPerSample = 0;
  std::vector<std::string> ignored;
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
    const std::string name = it.name();
    report.channels.push_back(name + " (" + typeName(it.channel().type) + ")");
    bytesPerSample += typeSize(it.channel().type);
    bool known = false;
    for (int c = 0; c < kChannels; ++c)
      if (name == names[c]) present[c] = known = true;
    if (!known) ignored.push_back(name);
  }
  if (!present[Z]) throw FileError(where, "deep image has no Z channel");
  if (!ignored.empty()) {
    std::string list;
    for (const std::string& n : ignored) list += (list.empty() ? "" : ", ") + n;
    report.notes.push_back("ignored channels: " + list);
  }
  if (!present[A]) report.notes.push_back("no A channel: every sample is taken as opaque");
  if (!present[R] || !present[G] || !present[B])
    report.notes.push_back("missing colour channels read as 0");

  std::unique_ptr<DeepSource> source;
  if (report.tiled) {
    const Imf::TileDescription td = header.tileDescription();
    if (td.mode != Imf::ONE_LEVEL)
      report.notes.push_back("the file has mipmap or ripmap levels; only level 0 was read");
    source = std::make_unique<TiledSource>(file, dw.min.y);
  } else {
    source = std::make_unique<ScanLineSource>(file);
  }

  // Pass 1: the sample counts, a band at a time, summed as they arrive so a lying file is
  // refused before its samples are allocated, and a truncated one fails before its full size.
  const uint64_t plausible =
      std::max<uint64_t>(fileSize, 1) * kMaxExpansion / std::max<uint64_t>(bytesPerSample, 1);
  std::vector<uint64_t> offsets{0};
  std::vector<unsigned> counts;
  std::vector<std::pair<int, int>> bands;  // data window rows [first, second)
  for (int y0 = dw.min.y; y0 <= dw.max.y;) {
    const int y1 = std::min(dw.max.y + 1, source->minimumBandEnd(y0) + (report.tiled ? 0 : 63));
    counts.assign(size_t(y1 - y0) * w, 0);
    Imf::DeepFrameBuffer fb;
    fb.insertSampleCountSlice(
        Imf::Slice(Imf::UINT, sliceBase(counts.data(), sizeof(unsigned), dw.min.x, y0, w),
                   sizeof(unsigned), sizeof(unsigned) * w));
    source->setFrameBuffer(fb);
    source->readCounts(y0, y1);
    offsets.reserve(offsets.size() + counts.size());
    for (unsigned n : counts) offsets.push_back(offsets.back() + n);
    const uint64_t total = offsets.back();
    if (total > kDeepExrMaxSamples)
      throw FileError(where, "sample counts total more than " + std::to_string(kDeepExrMaxSamples) +
                                 " samples, the most this reader accepts");
    if (total > plausible)
      throw FileError(where, "sample counts claim " + std::to_string(total) +
                                 " samples, more than a file of " + std::to_string(fileSize) +
                                 " bytes can hold: the file is corrupt");
    bands.push_back({y0, y1});
    y0 = y1;
  }

  // Bands for pass 2: scanline rows (tiled: rows of tiles, OpenEXR's smallest unit) merge
  // while they hold at most about kBandSamples samples, which bounds the temporary channel
  // buffers unless a single row or row of tiles holds more.
  std::vector<std::pair<int, int>> units;
  if (report.tiled) {
    units = bands;
  } else {
    for (int y = dw.min.y; y <= dw.max.y; ++y) units.push_back({y, y + 1});
  }
  std::vector<std::pair<int, int>> dataBands;
  for (const auto& unit : units) {
    if (!dataBands.empty()) {
      auto& last = dataBands.back();
      const uint64_t n =
          offsets[size_t(unit.second - dw.min.y) * w] - offsets[size_t(last.first - dw.min.y) * w];
      if (n <= kBandSamples) {
        last.second = unit.second;
        continue;
      }
    }
    dataBands.push_back(unit);
  }

  // Pass 2: the samples, converted to straight RGBA8 fragments.
  std::vector<Fragment> fragments(size_t(offsets.back()));
  std::vector<float> channel[kChannels];
  std::vector<float*> pointers[kChannels];
  uint64_t volumeSamples = 0;
  uint64_t splitSamples = 0;
  StraightLosses losses;
  StraightLosses pieceLosses;  // not counted: the samples themselves already were
  std::vector<std::pair<size_t, std::vector<Fragment>>> tidied;  // pixels with volume samples
  for (const auto& [y0, y1] : dataBands) {
    const size_t p0 = size_t(y0 - dw.min.y) * w;
    const size_t p1 = size_t(y1 - dw.min.y) * w;
    const uint64_t s0 = offsets[p0];
    const size_t samples = size_t(offsets[p1] - s0);
    counts.resize(p1 - p0);
    for (size_t p = p0; p < p1; ++p) counts[p - p0] = unsigned(offsets[p + 1] - offsets[p]);
    Imf::DeepFrameBuffer fb;
    fb.insertSampleCountSlice(
        Imf::Slice(Imf::UINT, sliceBase(counts.data(), sizeof(unsigned), dw.min.x, y0, w),
                   sizeof(unsigned), sizeof(unsigned) * w));
    for (int c = 0; c < kChannels; ++c) {
      if (!present[c]) continue;
      channel[c].assign(samples, 0.0f);
      pointers[c].resize(p1 - p0);
      for (size_t p = p0; p < p1; ++p) pointers[c][p - p0] = channel[c].data() + (offsets[p] - s0);
      fb.insert(
          names[c],
          Imf::DeepSlice(Imf::FLOAT, sliceBase(pointers[c].data(), sizeof(float*), dw.min.x, y0, w),
                         sizeof(float*), sizeof(float*) * w, sizeof(float)));
    }
    source->setFrameBuffer(fb);
    // OpenEXR reads scanline samples only after the counts were read into this frame buffer;
    // they must be the counts pass 1 sized the buffers for.
    source->readCounts(y0, y1);
    for (size_t p = p0; p < p1; ++p)
      if (counts[p - p0] != offsets[p + 1] - offsets[p])
        throw FileError(where, "sample counts changed while reading");
    source->readPixels(y0, y1);

    // Sample s of pixel p as the file holds it, its depth checked (-0 read as +0, which would
    // otherwise sort after every positive depth by key). A NaN or infinite ZBack cannot bound
    // a volume: such a sample stays a point.
    const auto sampleAt = [&](size_t p, uint64_t s) {
      const size_t i = size_t(s - s0);
      const auto value = [&](int c, float otherwise) {
        return present[c] ? channel[c][i] : otherwise;
      };
      float depth = channel[Z][i];
      if (std::isnan(depth) || depth < 0.0f)
        throw FileError(where, "pixel (" + std::to_string(p % w) + ", " + std::to_string(p / w) +
                                   ") has a " + (std::isnan(depth) ? "NaN" : "negative") +
                                   " depth (" + std::to_string(depth) + ")");
      if (depth == 0.0f) depth = 0.0f;
      const float back = value(ZBack, depth);
      return io::DeepSample{depth,          std::isfinite(back) ? std::max(back, depth) : depth,
                            value(R, 0.0f), value(G, 0.0f),
                            value(B, 0.0f), value(A, 1.0f)};
    };
    for (size_t p = p0; p < p1; ++p) {
      bool hasVolume = false;
      for (uint64_t s = offsets[p]; s < offsets[p + 1]; ++s) {
        const io::DeepSample d = sampleAt(p, s);
        if (d.isVolume()) {
          hasVolume = true;
          ++volumeSamples;
        }
        fragments[size_t(s)] = straightFragment(d.r, d.g, d.b, d.a, d.front, losses);
      }
      if (!hasVolume) continue;
      std::vector<io::DeepSample> pixelSamples;
      for (uint64_t s = offsets[p]; s < offsets[p + 1]; ++s) pixelSamples.push_back(sampleAt(p, s));
      std::vector<io::DeepSample> tidy;
      try {
        tidy = io::tidyVolumeSamples(pixelSamples, kDeepExrMaxSamples - splitSamples);
      } catch (const std::length_error&) {
        throw FileError(where, "the volume samples of pixel (" + std::to_string(p % w) + ", " +
                                   std::to_string(p / w) + ") split into more than " +
                                   std::to_string(kDeepExrMaxSamples) + " pieces");
      }
      std::vector<Fragment> pieces;
      pieces.reserve(tidy.size());
      for (const io::DeepSample& t : tidy)
        pieces.push_back(straightFragment(t.r, t.g, t.b, t.a, t.front, pieceLosses));
      splitSamples += pieces.size();
      tidied.emplace_back(p, std::move(pieces));
    }
  }
  if (volumeSamples) {
    report.notes.push_back(std::to_string(volumeSamples) + " volume samples (ZBack > Z) in " +
                           std::to_string(tidied.size()) +
                           " pixels were split where samples overlap and merged where they "
                           "coincide (the OpenEXR rules), each piece kept as a fragment at its "
                           "front depth: " +
                           std::to_string(splitSamples) + " fragments in those pixels");
    replacePixels(offsets, fragments, tidied);
  }
  if (losses.emissive)
    report.notes.push_back(std::to_string(losses.emissive) +
                           " samples with colour but alpha 0 (emission) read as colour 0: "
                           "fragments hold straight colour");
  if (losses.clamped)
    report.notes.push_back(std::to_string(losses.clamped) +
                           " samples with colour above alpha or alpha above 1 were clamped to 1");

  DeepImage image(width, height, std::move(offsets), std::move(fragments));
  image.sortPixels();
  return image;
}

}  // namespace

DeepImage readDeepExr(const std::filesystem::path& path, DeepReadReport* report) {
  DeepReadReport local;
  DeepReadReport& r = report ? *report : local;
  r = DeepReadReport{};
  try {
    return readFile(path, r);
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw FileError(path.string(), "too large to read into memory");
  } catch (const std::exception& e) {
    // OpenEXR 3's Iex exceptions are std::exceptions: corrupt data, truncation, bad headers.
    throw FileError(path.string(), std::string("not a readable deep OpenEXR file: ") + e.what());
  }
}

}  // namespace deepimage
