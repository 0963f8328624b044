// Reading deep OpenEXR files: as a DeepImage of fragments, as float samples, as counts only, or
// flattened a band at a time. Files come from anywhere, so nothing in a header is trusted: the
// size is capped, the sample counts are read (a band at a time) and summed, and what they need
// checked against the memory budget, before any per-sample memory is allocated; every OpenEXR
// exception becomes a FileError.
#include <ImfChannelList.h>
#include <ImfDeepFrameBuffer.h>
#include <ImfDeepImageStateAttribute.h>
#include <ImfDeepScanLineInputPart.h>
#include <ImfDeepTiledInputPart.h>
#include <ImfHeader.h>
#include <ImfIntAttribute.h>
#include <ImfMultiPartInputFile.h>
#include <ImfPartType.h>
#include <ImfStringAttribute.h>
#include <ImfTileDescription.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <fstream>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"
#include "deepimage/Octahedral.h"
#include "io/DeepExrCamera.h"
#include "io/ExrThreads.h"
#include "io/VolumeSamples.h"

namespace deepimage {
namespace {

// Deflate expands at most about 1032:1 and RLE 64:1 (deep files allow no other compression),
// so a file cannot hold more sample bytes than this many times its size. Counts that claim
// more are lies, refused before they cost memory.
constexpr uint64_t kMaxExpansion = 2048;
// Sample bands grow to about this many samples, bounding the temporary channel buffers (about
// 48 bytes a sample: six float channels and the samples made of them).
constexpr uint64_t kBandSamples = uint64_t(1) << 21;
// Scanline rows whose counts are read at once.
constexpr int kCountRows = 64;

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
  ScanLineSource(Imf::MultiPartInputFile& file, int part) : mPart(file, part) {}
  void setFrameBuffer(const Imf::DeepFrameBuffer& fb) override { mPart.setFrameBuffer(fb); }
  void readCounts(int y0, int y1) override { mPart.readPixelSampleCounts(y0, y1 - 1); }
  void readPixels(int y0, int y1) override { mPart.readPixels(y0, y1 - 1); }
  int minimumBandEnd(int y) const override { return y + 1; }

 private:
  Imf::DeepScanLineInputPart mPart;
};

class TiledSource : public DeepSource {
 public:
  TiledSource(Imf::MultiPartInputFile& file, int minY, int part)
      : mPart(file, part), mMinY(minY), mTileHeight(int(mPart.tileYSize())) {}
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

// An open deep part, its header checked and described in the report, read as bands of rows:
// counts only, or counts and samples. Every product of this file (fragments, float samples,
// counts, a flattened image) is one pass or two over it.
class DeepExrFile {
 public:
  // wantNormals: read N.X, N.Y, N.Z too (otherwise they are ignored channels, as before).
  DeepExrFile(const std::filesystem::path& path, DeepReadReport& report,
              const DeepReadOptions& options, bool wantNormals = false);
  // During forEachSampleBand's onBand, with wantNormals and report.normals: the band's
  // world-space normal component axis (0..2) of sample i, in the order the samples come.
  const float* bandNormals(int axis) const { return mChannel[NX + axis].data(); }

  const PixelWindow& dataWindow() const { return mReport.dataWindow; }
  size_t width() const { return mWidth; }
  size_t pixelCount() const { return mWidth * size_t(mReport.dataWindow.height()); }

  // Refuses (FileError) a read needing more than the memory budget.
  void checkMemory(uint64_t bytes, const std::string& what) const;

  // Rows [y0, y1) and their counts, first row first, read in bands; progress runs from `from`
  // to `to` of the whole read.
  using CountBand = std::function<void(int y0, int y1, const unsigned* counts)>;
  void forEachCountBand(const CountBand& onBand, double from, double to);

  // The same with the samples, in bands of at most about kBandSamples samples (unless one row
  // of pixels or tiles holds more): counts[i] samples of pixel i of the band, in file order.
  using SampleBand =
      std::function<void(int y0, int y1, const unsigned* counts, const io::DeepSample* samples)>;
  void forEachSampleBand(const SampleBand& onBand, double from, double to);

 private:
  enum { R, G, B, A, Z, ZBack, NX, NY, NZ, kChannels };
  void readCountBand(int y0, int y1, std::vector<unsigned>& counts);
  void checkTotal(uint64_t total) const;
  void progress(double f) const {
    if (mOptions.progress) mOptions.progress(f);
  }

  std::string mWhere;
  DeepReadReport& mReport;
  const DeepReadOptions& mOptions;
  uint64_t mFileSize = 0;
  std::unique_ptr<Imf::MultiPartInputFile> mFile;
  std::unique_ptr<DeepSource> mSource;
  size_t mWidth = 0;
  bool mPresent[kChannels] = {};
  std::vector<float> mChannel[kChannels];  // one band's samples, channel by channel
  uint64_t mPlausible = 0;
};

const auto& kChannelNames = io::kDeepChannels;

DeepExrFile::DeepExrFile(const std::filesystem::path& path, DeepReadReport& report,
                         const DeepReadOptions& options, bool wantNormals)
    : mWhere(path.string()), mReport(report), mOptions(options) {
  std::error_code ec;
  mFileSize = std::filesystem::file_size(path, ec);
  if (ec) throw FileError(mWhere, "cannot read: " + ec.message());
  checkHeaderSizes(path, mFileSize);

  io::useExrThreads();
  mFile = std::make_unique<Imf::MultiPartInputFile>(path.c_str());
  if (mFile->parts() < 1) throw FileError(mWhere, "no image parts");
  const int part = options.part;
  if (part < 0 || part >= mFile->parts()) {
    // A mipmap's parts are its levels (DeepExrPart); a single image has level 0 only.
    const std::string n = std::to_string(part), last = std::to_string(mFile->parts() - 1);
    if (mFile->header(0).findTypedAttribute<Imf::IntAttribute>("deepimage:mipmapLevel"))
      throw FileError(mWhere, "has no level " + n + " (its levels are 0 to " + last + ")");
    if (mFile->parts() == 1)
      throw FileError(mWhere, "has no level " + n + " (one image, not a `deepimage mipmap`)");
    throw FileError(mWhere, "has no part " + n + " (its parts are 0 to " + last + ")");
  }
  const Imf::Header& header = mFile->header(part);
  report.parts = mFile->parts();
  report.part = part;
  report.partName = header.hasName() ? header.name() : std::string();
  if (const auto* level = header.findTypedAttribute<Imf::IntAttribute>("deepimage:mipmapLevel"))
    report.mipmapLevel = level->value();
  if (const auto* method = header.findTypedAttribute<Imf::StringAttribute>("deepimage:mipmap"))
    report.mipmapMethod = method->value();
  if (mFile->parts() > 1 && !report.mipmapLevel)
    report.notes.push_back("the file has " + std::to_string(mFile->parts()) + " parts; only part " +
                           std::to_string(part) + " was read");
  const std::string type = header.hasType() ? header.type() : std::string("scanlineimage");
  if (type != Imf::DEEPSCANLINE && type != Imf::DEEPTILE)
    throw FileError(mWhere, "not a deep OpenEXR image (its type is " + type + ")");
  report.tiled = type == Imf::DEEPTILE;
  report.compression = compressionName(header.compression());
  const auto* state = header.findTypedAttribute<Imf::DeepImageStateAttribute>("deepImageState");
  report.deepImageState = state ? stateName(state->value()) : "none";

  const Imath::Box2i dw = header.dataWindow();
  const Imath::Box2i disp = header.displayWindow();
  report.dataWindow = {dw.min.x, dw.min.y, dw.max.x, dw.max.y};
  report.displayWindow = {disp.min.x, disp.min.y, disp.max.x, disp.max.y};
  if (report.mipmapLevel.value_or(0) > 0) report.displayWindow = report.dataWindow;
  const int64_t w64 = report.dataWindow.width64();
  const int64_t h64 = report.dataWindow.height64();
  if (w64 < 1 || h64 < 1 || w64 > kDeepExrMaxDimension || h64 > kDeepExrMaxDimension)
    throw FileError(mWhere, "data window of " + std::to_string(w64) + "x" + std::to_string(h64) +
                                " pixels is outside 1.." + std::to_string(kDeepExrMaxDimension) +
                                " on a side");
  if (report.displayWindow.empty()) throw FileError(mWhere, "the display window is empty");
  mWidth = size_t(w64);

  // The channels a sample holds here; the rest are ignored, but their bytes still count toward
  // what the file must contain.
  uint64_t bytesPerSample = 0;
  bool allHalf = true;
  std::vector<std::string> ignored;
  bool normalFound[3] = {};
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
    const std::string name = it.name();
    report.channels.push_back(name + " (" + typeName(it.channel().type) + ")");
    bytesPerSample += typeSize(it.channel().type);
    bool known = false;
    for (int c = 0; c < (wantNormals ? int(kChannels) : int(NX)); ++c)
      if (name == kChannelNames[c]) {
        mPresent[c] = known = true;
        if (c <= A && it.channel().type != Imf::HALF) allHalf = false;
      }
    for (int a = 0; a < 3; ++a) normalFound[a] |= name == io::kNormalChannels[a];
    if (!known) ignored.push_back(name);
  }
  if (!mPresent[Z]) throw FileError(mWhere, "deep image has no Z channel");
  // The geometry: normals only whole, the camera only when it makes one.
  report.normals = normalFound[0] && normalFound[1] && normalFound[2];
  if (!report.normals) mPresent[NX] = mPresent[NY] = mPresent[NZ] = false;
  if (report.normals && !wantNormals)  // reported as normals, not as ignored channels
    std::erase_if(ignored, [](const std::string& n) {
      return n == io::kNormalChannels[0] || n == io::kNormalChannels[1] ||
             n == io::kNormalChannels[2];
    });
  try {
    report.camera = io::readCameraAttributes(header, mWhere);
  } catch (const FileError& e) {
    report.notes.push_back(std::string("capture camera ignored: ") + e.what());
  }
  glm::mat4 worldToCamera, worldToNdc;
  if (io::hasStandardCameraMatrices(header, &worldToCamera, &worldToNdc)) {
    report.worldToCamera = worldToCamera;
    report.worldToNdc = worldToNdc;
  }
  report.halfColour = allHalf && (mPresent[R] || mPresent[G] || mPresent[B] || mPresent[A]);
  if (!ignored.empty()) {
    std::string list;
    for (const std::string& n : ignored) list += (list.empty() ? "" : ", ") + n;
    report.notes.push_back("ignored channels: " + list);
  }
  if (!mPresent[A]) report.notes.push_back("no A channel: every sample is taken as opaque");
  if (!mPresent[R] || !mPresent[G] || !mPresent[B])
    report.notes.push_back("missing colour channels read as 0");

  if (report.tiled) {
    const Imf::TileDescription td = header.tileDescription();
    if (td.mode != Imf::ONE_LEVEL)
      report.notes.push_back("the file has mipmap or ripmap levels; only level 0 was read");
    mSource = std::make_unique<TiledSource>(*mFile, dw.min.y, part);
  } else {
    mSource = std::make_unique<ScanLineSource>(*mFile, part);
  }
  mPlausible =
      std::max<uint64_t>(mFileSize, 1) * kMaxExpansion / std::max<uint64_t>(bytesPerSample, 1);
}

void DeepExrFile::checkMemory(uint64_t bytes, const std::string& what) const {
  const uint64_t budget =
      mOptions.maxMemoryBytes ? mOptions.maxMemoryBytes : defaultDeepReadBudget();
  if (bytes <= budget) return;
  const auto mib = [](uint64_t b) { return std::to_string((b + (1 << 20) - 1) >> 20) + " MiB"; };
  throw FileError(mWhere, what + " would take " + mib(bytes) + ", over the memory budget of " +
                              mib(budget) +
                              (mOptions.maxMemoryBytes ? " (--max-memory)"
                                                       : " (3/4 of this machine's memory; "
                                                         "--max-memory sets another)"));
}

void DeepExrFile::checkTotal(uint64_t total) const {
  if (total > kDeepExrMaxSamples)
    throw FileError(mWhere, "sample counts total more than " + std::to_string(kDeepExrMaxSamples) +
                                " samples, the most this reader accepts");
  if (total > mPlausible)
    throw FileError(mWhere, "sample counts claim " + std::to_string(total) +
                                " samples, more than a file of " + std::to_string(mFileSize) +
                                " bytes can hold: the file is corrupt");
}

void DeepExrFile::readCountBand(int y0, int y1, std::vector<unsigned>& counts) {
  counts.assign(size_t(y1 - y0) * mWidth, 0);
  Imf::DeepFrameBuffer fb;
  fb.insertSampleCountSlice(Imf::Slice(
      Imf::UINT, sliceBase(counts.data(), sizeof(unsigned), dataWindow().minX, y0, mWidth),
      sizeof(unsigned), sizeof(unsigned) * mWidth));
  mSource->setFrameBuffer(fb);
  mSource->readCounts(y0, y1);
}

// Counts a band at a time, summed as they arrive so a lying file is refused before its samples
// are allocated, and a truncated one fails before its full size.
void DeepExrFile::forEachCountBand(const CountBand& onBand, double from, double to) {
  const PixelWindow& dw = dataWindow();
  std::vector<unsigned> counts;
  uint64_t total = 0;
  for (int y0 = dw.minY; y0 <= dw.maxY;) {
    const int y1 =
        std::min(dw.maxY + 1, mSource->minimumBandEnd(y0) + (mReport.tiled ? 0 : kCountRows - 1));
    readCountBand(y0, y1, counts);
    for (unsigned n : counts) total += n;
    checkTotal(total);
    onBand(y0, y1, counts.data());
    progress(from + (to - from) * double(y1 - dw.minY) / double(dw.height64()));
    y0 = y1;
  }
  mReport.samples = total;
}

void DeepExrFile::forEachSampleBand(const SampleBand& onBand, double from, double to) {
  const PixelWindow& dw = dataWindow();
  const size_t w = mWidth;
  std::vector<unsigned> counts, bandCounts;
  std::vector<float>* channel = mChannel;
  std::vector<float*> pointers[kChannels];
  std::vector<io::DeepSample> samples;
  uint64_t total = 0;
  forEachCountBand(
      [&](int cy0, int cy1, const unsigned* countBand) {
        // Rows (tiled: the whole row of tiles, OpenEXR's smallest unit) grouped into bands of
        // at most about kBandSamples samples.
        std::vector<uint64_t> rowSamples(size_t(cy1 - cy0), 0);
        for (size_t i = 0; i < rowSamples.size() * w; ++i) rowSamples[i / w] += countBand[i];
        for (int y0 = cy0; y0 < cy1;) {
          int y1 = y0 + 1;
          uint64_t n = rowSamples[size_t(y0 - cy0)];
          while (y1 < cy1 && (mReport.tiled || n + rowSamples[size_t(y1 - cy0)] <= kBandSamples))
            n += rowSamples[size_t(y1++ - cy0)];
          total += n;
          checkTotal(total);

          const size_t pixels = size_t(y1 - y0) * w;
          const unsigned* expected = countBand + size_t(y0 - cy0) * w;
          bandCounts.assign(expected, expected + pixels);
          Imf::DeepFrameBuffer fb;
          fb.insertSampleCountSlice(
              Imf::Slice(Imf::UINT, sliceBase(bandCounts.data(), sizeof(unsigned), dw.minX, y0, w),
                         sizeof(unsigned), sizeof(unsigned) * w));
          for (int c = 0; c < kChannels; ++c) {
            if (!mPresent[c]) continue;
            channel[c].assign(size_t(n), 0.0f);
            pointers[c].resize(pixels);
            size_t at = 0;
            for (size_t p = 0; p < pixels; ++p) {
              pointers[c][p] = channel[c].data() + at;
              at += expected[p];
            }
            fb.insert(kChannelNames[c],
                      Imf::DeepSlice(Imf::FLOAT,
                                     sliceBase(pointers[c].data(), sizeof(float*), dw.minX, y0, w),
                                     sizeof(float*), sizeof(float*) * w, sizeof(float)));
          }
          mSource->setFrameBuffer(fb);
          // OpenEXR reads scanline samples only after the counts were read into this frame
          // buffer; they must be the counts the buffers were sized for.
          mSource->readCounts(y0, y1);
          for (size_t p = 0; p < pixels; ++p)
            if (bandCounts[p] != expected[p])
              throw FileError(mWhere, "sample counts changed while reading");
          mSource->readPixels(y0, y1);

          // Each sample's depth checked (-0 read as +0, which would otherwise sort after every
          // positive depth by key). A NaN or infinite ZBack cannot bound a volume: such a
          // sample stays a point.
          samples.resize(size_t(n));
          size_t i = 0;
          for (size_t p = 0; p < pixels; ++p) {
            for (unsigned k = 0; k < expected[p]; ++k, ++i) {
              const auto value = [&](int c, float otherwise) {
                return mPresent[c] ? channel[c][i] : otherwise;
              };
              float depth = channel[Z][i];
              if (std::isnan(depth) || depth < 0.0f)
                throw FileError(mWhere, "pixel (" + std::to_string(dw.minX + int(p % w)) + ", " +
                                            std::to_string(y0 + int(p / w)) + ") has a " +
                                            (std::isnan(depth) ? "NaN" : "negative") + " depth (" +
                                            std::to_string(depth) + ")");
              if (depth == 0.0f) depth = 0.0f;
              const float back = value(ZBack, depth);
              samples[i] = io::DeepSample{
                  depth,          std::isfinite(back) ? std::max(back, depth) : depth,
                  value(R, 0.0f), value(G, 0.0f),
                  value(B, 0.0f), value(A, 1.0f)};
            }
          }
          onBand(y0, y1, expected, samples.data());
          y0 = y1;
        }
      },
      from, to);
}

// Offsets of every pixel of the file from its counts: the first of two passes.
std::vector<uint64_t> readOffsets(DeepExrFile& file, uint64_t bytesPerSample,
                                  const std::string& what, double progressTo) {
  const size_t pixels = file.pixelCount();
  // OpenEXR 3.1 itself keeps a 4-byte sample count for every pixel of a deep scanline part.
  file.checkMemory(uint64_t(pixels + 1) * sizeof(uint64_t) + uint64_t(pixels) * 4,
                   "the sample offsets of " + what);
  std::vector<uint64_t> offsets(pixels + 1, 0);  // sized once: growing it per band is quadratic
  file.forEachCountBand(
      [&](int y0, int y1, const unsigned* counts) {
        const size_t p0 = size_t(y0 - file.dataWindow().minY) * file.width();
        const size_t n = size_t(y1 - y0) * file.width();
        for (size_t i = 0; i < n; ++i) offsets[p0 + i + 1] = offsets[p0 + i] + counts[i];
      },
      0.0, progressTo);
  file.checkMemory(uint64_t(pixels + 1) * sizeof(uint64_t) + uint64_t(pixels) * 4 +
                       offsets.back() * bytesPerSample,
                   "the " + std::to_string(offsets.back()) + " samples of " + what);
  return offsets;
}

DeepImage readFile(const std::filesystem::path& path, DeepReadReport& report,
                   const DeepReadOptions& options, std::vector<uint32_t>* normals = nullptr) {
  const std::string where = path.string();
  DeepExrFile file(path, report, options, normals != nullptr);
  std::vector<uint64_t> offsets = readOffsets(file, sizeof(Fragment), "the image", 0.2);
  // Normals are kept in eye space: the capture camera turns the file's world-space ones.
  const bool withNormals = normals && report.normals && report.camera;
  if (normals) normals->clear();
  if (normals && report.normals && !report.camera)
    report.notes.push_back("normals ignored: the file has no capture camera");
  if (withNormals) normals->resize(size_t(offsets.back()));
  const glm::mat3 worldToEye =
      report.camera ? glm::mat3(report.camera->viewMatrix()) : glm::mat3(1);

  // Pass 2: the samples, converted to straight RGBA8 fragments.
  std::vector<Fragment> fragments(size_t(offsets.back()));
  const size_t w = file.width();
  const PixelWindow& dw = file.dataWindow();
  uint64_t volumeSamples = 0;
  uint64_t splitSamples = 0;
  StraightLosses losses;
  StraightLosses pieceLosses;  // not counted: the samples themselves already were
  std::vector<std::pair<size_t, std::vector<Fragment>>> tidied;  // pixels with volume samples
  file.forEachSampleBand(
      [&](int y0, int y1, const unsigned* counts, const io::DeepSample* samples) {
        const size_t p0 = size_t(y0 - dw.minY) * w;
        const size_t p1 = size_t(y1 - dw.minY) * w;
        for (size_t p = p0; p < p1; ++p)
          if (counts[p - p0] != offsets[p + 1] - offsets[p])
            throw FileError(where, "sample counts changed while reading");
        const io::DeepSample* pixelSamples = samples;
        if (withNormals) {
          const float* n[3] = {file.bandNormals(0), file.bandNormals(1), file.bandNormals(2)};
          const size_t bandSamples = size_t(offsets[p1] - offsets[p0]);
          uint32_t* out = normals->data() + offsets[p0];
          for (size_t i = 0; i < bandSamples; ++i)
            out[i] = encodeOctahedral(worldToEye * glm::vec3(n[0][i], n[1][i], n[2][i]));
        }
        for (size_t p = p0; p < p1; ++p) {
          const unsigned n = counts[p - p0];
          bool hasVolume = false;
          for (unsigned k = 0; k < n; ++k) {
            const io::DeepSample& d = pixelSamples[k];
            if (d.isVolume()) {
              hasVolume = true;
              ++volumeSamples;
            }
            fragments[size_t(offsets[p] + k)] =
                straightFragment(d.r, d.g, d.b, d.a, d.front, losses);
          }
          if (hasVolume) {
            std::vector<io::DeepSample> tidy;
            try {
              tidy = io::tidyVolumeSamples({pixelSamples, pixelSamples + n},
                                           kDeepExrMaxSamples - splitSamples);
            } catch (const std::length_error&) {
              throw FileError(where, "the volume samples of pixel (" +
                                         std::to_string(dw.minX + int(p % w)) + ", " +
                                         std::to_string(dw.minY + int(p / w)) +
                                         ") split into more than " +
                                         std::to_string(kDeepExrMaxSamples) + " pieces");
            }
            std::vector<Fragment> pieces;
            pieces.reserve(tidy.size());
            for (const io::DeepSample& t : tidy)
              pieces.push_back(straightFragment(t.r, t.g, t.b, t.a, t.front, pieceLosses));
            splitSamples += pieces.size();
            tidied.emplace_back(p, std::move(pieces));
          }
          pixelSamples += n;
        }
      },
      0.2, 1.0);
  if (volumeSamples) {
    report.notes.push_back(std::to_string(volumeSamples) + " volume samples (ZBack > Z) in " +
                           std::to_string(tidied.size()) +
                           " pixels were split where samples overlap and merged where they "
                           "coincide (the OpenEXR rules), each piece kept as a fragment at its "
                           "front depth: " +
                           std::to_string(splitSamples) + " fragments in those pixels");
    replacePixels(offsets, fragments, tidied);
    if (withNormals) {
      normals->clear();
      report.notes.push_back("normals dropped: volume samples split into pieces without normals");
    }
  }
  if (losses.emissive)
    report.notes.push_back(std::to_string(losses.emissive) +
                           " samples with colour but alpha 0 (emission) read as colour 0: "
                           "fragments hold straight colour");
  if (losses.clamped)
    report.notes.push_back(std::to_string(losses.clamped) +
                           " samples with colour above alpha or alpha above 1 were clamped to 1");

  DeepImage image(report.dataWindow, report.displayWindow, std::move(offsets),
                  std::move(fragments));
  if (normals && !normals->empty())
    image.sortPixels(std::span<uint32_t>(*normals));
  else
    image.sortPixels();
  return image;
}

DeepSamples readSamplesFile(const std::filesystem::path& path, DeepReadReport& report,
                            const DeepReadOptions& options) {
  DeepExrFile file(path, report, options);
  DeepSamples out;
  out.offsets = readOffsets(file, sizeof(io::DeepSample), "the image", 0.2);
  out.samples.resize(size_t(out.offsets.back()));
  out.dataWindow = report.dataWindow;
  out.displayWindow = report.displayWindow;
  out.halfColour = report.halfColour;
  file.forEachSampleBand(
      [&](int y0, int y1, const unsigned* counts, const io::DeepSample* samples) {
        const size_t p0 = size_t(y0 - file.dataWindow().minY) * file.width();
        const size_t pixels = size_t(y1 - y0) * file.width();
        uint64_t n = 0;
        for (size_t p = 0; p < pixels; ++p) {
          if (counts[p] != out.offsets[p0 + p + 1] - out.offsets[p0 + p])
            throw FileError(path.string(), "sample counts changed while reading");
          n += counts[p];
        }
        std::copy(samples, samples + n, out.samples.begin() + ptrdiff_t(out.offsets[p0]));
      },
      0.2, 1.0);
  return out;
}

Image flattenFile(const std::filesystem::path& path, glm::vec4 background, DeepReadReport& report,
                  const DeepReadOptions& options) {
  DeepExrFile file(path, report, options);
  const size_t w = file.width();
  const PixelWindow& dw = file.dataWindow();
  // The flat image, and the channel buffers and samples of one band.
  file.checkMemory(uint64_t(file.pixelCount()) * (sizeof(glm::vec4) + 4) + kBandSamples * 48,
                   "the flattened image");
  Image image(int(w), dw.height());
  uint64_t volumeSamples = 0;
  file.forEachSampleBand(
      [&](int y0, int y1, const unsigned* counts, const io::DeepSample* samples) {
        const size_t p0 = size_t(y0 - dw.minY) * w;
        const size_t pixels = size_t(y1 - y0) * w;
        std::vector<uint64_t> first(pixels + 1, 0);
        for (size_t p = 0; p < pixels; ++p) first[p + 1] = first[p] + counts[p];
        for (uint64_t s = 0; s < first.back(); ++s) volumeSamples += samples[s].isVolume();
        tbb::parallel_for(tbb::blocked_range<size_t>(0, pixels, 1024), [&](auto range) {
          for (size_t p = range.begin(); p != range.end(); ++p)
            image.pixels[p0 + p] =
                flattenSamples({samples + first[p], samples + first[p + 1]}, background);
        });
      },
      0.0, 1.0);
  if (volumeSamples)
    report.notes.push_back(std::to_string(volumeSamples) +
                           " volume samples (ZBack > Z) were split where samples overlap and "
                           "merged where they coincide (the OpenEXR rules)");
  return image;
}

// Every OpenEXR exception a FileError naming the path.
template <typename Read>
auto guarded(const std::filesystem::path& path, DeepReadReport* report, Read read) {
  DeepReadReport local;
  DeepReadReport& r = report ? *report : local;
  r = DeepReadReport{};
  try {
    return read(r);
  } catch (const Error&) {
    throw;
  } catch (const std::bad_alloc&) {
    throw FileError(path.string(), "too large to read into memory");
  } catch (const std::exception& e) {
    // OpenEXR 3's Iex exceptions are std::exceptions: corrupt data, truncation, bad headers.
    throw FileError(path.string(), std::string("not a readable deep OpenEXR file: ") + e.what());
  }
}

}  // namespace

uint64_t defaultDeepReadBudget() {
  const long pages = sysconf(_SC_PHYS_PAGES);
  const long pageSize = sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || pageSize <= 0) return uint64_t(16) << 30;
  return uint64_t(pages) / 4 * 3 * uint64_t(pageSize);
}

DeepImage readDeepExr(const std::filesystem::path& path, DeepReadReport* report,
                      const DeepReadOptions& options) {
  return guarded(path, report, [&](DeepReadReport& r) { return readFile(path, r, options); });
}

DeepImage readDeepExr(const std::filesystem::path& path, std::vector<uint32_t>& normals,
                      DeepReadReport* report, const DeepReadOptions& options) {
  return guarded(path, report,
                 [&](DeepReadReport& r) { return readFile(path, r, options, &normals); });
}

DeepSamples readDeepExrSamples(const std::filesystem::path& path, DeepReadReport* report,
                               const DeepReadOptions& options) {
  return guarded(path, report,
                 [&](DeepReadReport& r) { return readSamplesFile(path, r, options); });
}

void readDeepExrCounts(const std::filesystem::path& path,
                       const std::function<void(int y, std::span<const uint32_t> row)>& onRow,
                       DeepReadReport* report, const DeepReadOptions& options) {
  guarded(path, report, [&](DeepReadReport& r) {
    DeepExrFile file(path, r, options);
    file.forEachCountBand(
        [&](int y0, int y1, const unsigned* counts) {
          for (int y = y0; y < y1; ++y)
            onRow(y, {counts + size_t(y - y0) * file.width(), file.width()});
        },
        0.0, 1.0);
    return 0;
  });
}

Image flattenDeepExr(const std::filesystem::path& path, glm::vec4 background,
                     DeepReadReport* report, const DeepReadOptions& options) {
  return guarded(path, report,
                 [&](DeepReadReport& r) { return flattenFile(path, background, r, options); });
}

}  // namespace deepimage
