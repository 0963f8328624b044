#pragma once
// Deep OpenEXR files: a DeepImage as a deep scanline file, and any deep scanline or deep tiled
// file back as a DeepImage. OpenEXR deep samples are premultiplied; Fragments are straight, so
// colour is multiplied by alpha on the way out and divided on the way in. Files keep their data
// and display windows (PixelWindow.h) through every read and write.
//
// Fragments hold 8-bit colour; production files hold half or float HDR colour. What must not
// lose it (merge, flatten) works on DeepSamples instead: the samples in float as the file has
// them, premultiplied, with Z and ZBack.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <glm/glm.hpp>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "deepimage/Camera.h"
#include "deepimage/DeepImage.h"
#include "deepimage/Image.h"
#include "deepimage/PixelWindow.h"

namespace deepimage {

struct DeepExrOptions {
  // R, G, B, A as 16-bit halves instead of 32-bit floats; Z and ZBack are always float, since
  // halves cannot tell depths apart finely enough to keep the sample order.
  bool halfChannels = false;
};

// Writes a deep scanline OpenEXR file (ZIPS) with the image's data and display windows:
// channels R, G, B, A (premultiplied), Z and ZBack (= Z: fragments are point samples), each
// pixel's samples front to back, and a deepImageState of tidy, or sorted when a pixel holds two
// samples at the same depth. The file appears whole or not at all. Throws FileError naming the
// path.
void writeDeepExr(const std::filesystem::path& path, const DeepImage& image,
                  DeepExrOptions options = {});

// A geometry capture in a deep file (docs/CONNECTIVITY.md): each fragment's eye-space normal
// (Octahedral.h) as the float deep channels N.X, N.Y, N.Z in world space, and the capture
// camera as OpenEXR's standard worldToCamera and worldToNDC attributes plus deepimage:
// attributes that rebuild it exactly (projection, eye, target, up, fovY, orthoHeight, near,
// far). Normals need the camera; a camera alone may be written.
struct DeepExrGeometry {
  std::span<const uint32_t> normals;  // beside image.fragments(), or empty
  const Camera* camera = nullptr;
};
void writeDeepExr(const std::filesystem::path& path, const DeepImage& image,
                  const DeepExrGeometry& geometry, DeepExrOptions options = {});

// A multi-part deep file: each part a deep scanline image as writeDeepExr writes one, under its
// own name, with its own data window, geometry and camera (OpenEXR makes every part share the
// first's display window). A deep mipmap is one part per level (docs/MIPMAP.md): part i is
// level i, its data window the level's size at the origin, tagged deepimage:mipmapLevel (int)
// and deepimage:mipmap (how it was built: "2d", "3d", "discard", "regular"). OpenImageIO
// reads parts as subimages.
struct DeepExrPart {
  std::string name;  // unique in the file
  const DeepImage* image = nullptr;
  DeepExrGeometry geometry;
  int mipmapLevel = -1;      // written when >= 0
  std::string mipmapMethod;  // written when not empty
};
void writeDeepExrParts(const std::filesystem::path& path, std::span<const DeepExrPart> parts,
                       DeepExrOptions options = {});

// One deep sample as a file holds it: premultiplied colour, front depth Z and back depth ZBack.
struct DeepSample {
  float front = 0.0f;  // Z
  float back = 0.0f;   // ZBack; equal to front for a point sample
  float r = 0.0f, g = 0.0f, b = 0.0f, a = 0.0f;
  bool isVolume() const { return back > front; }
};

// A deep image as float samples: pixel p of the data window (row by row) holds samples
// offsets[p] .. offsets[p + 1].
struct DeepSamples {
  PixelWindow dataWindow;
  PixelWindow displayWindow;
  std::vector<uint64_t> offsets{0};
  std::vector<DeepSample> samples;
  bool halfColour = false;  // every colour channel the file had (R, G, B, A) was half

  size_t pixelCount() const { return size_t(dataWindow.width()) * size_t(dataWindow.height()); }
  std::span<const DeepSample> pixel(size_t p) const {
    return {samples.data() + offsets[p], samples.data() + offsets[p + 1]};
  }
};

// Writes DeepSamples as given (each pixel's samples must already be in file order), R, G, B, A
// half when options.halfChannels. The deepImageState written is what the samples are: tidy,
// sorted or messy.
void writeDeepExr(const std::filesystem::path& path, const DeepSamples& image,
                  DeepExrOptions options = {});

// What reading a file found beyond the pixels: its header, for `deepimage info`, and notes on
// anything the reader changed or dropped (extra channels, split volume samples).
struct DeepReadReport {
  std::vector<std::string> notes;
  std::vector<std::string> channels;  // every channel in the file, with its type ("R (half)")
  std::string compression;
  std::string deepImageState;  // "messy", "sorted", "non-overlapping", "tidy" or "none"
  bool tiled = false;
  PixelWindow dataWindow;
  PixelWindow displayWindow;
  bool halfColour = false;  // every colour channel present (R, G, B, A) is half
  uint64_t samples = 0;     // as the file's counts give them, before volume samples are split
  // Geometry (DeepExrGeometry): the capture camera from the deepimage: attributes, whether
  // the file has N.X, N.Y and N.Z, and OpenEXR's standard camera matrices when present (as
  // the file stores them: OpenEXR's camera space, row vectors read as a column-major glm
  // matrix).
  std::optional<Camera> camera;
  bool normals = false;
  std::optional<glm::mat4> worldToCamera;
  std::optional<glm::mat4> worldToNdc;
  // Parts (DeepExrPart): how many the file has, which was read, its name and mipmap tags. A
  // mipmap level above 0 reports its data window as its display window too (what a flat image
  // of the level covers; the file's display window is level 0's).
  int parts = 1;
  int part = 0;
  std::string partName;
  std::optional<int> mipmapLevel;
  std::string mipmapMethod;
};

// Limits that keep a hostile header from making the reader allocate without bound.
inline constexpr int kDeepExrMaxDimension = 16384;
inline constexpr uint64_t kDeepExrMaxSamples = uint64_t(1) << 31;

// The memory a read may take when the caller names no budget: three quarters of this machine's
// physical memory.
uint64_t defaultDeepReadBudget();

struct DeepReadOptions {
  // Bytes the pixels read into memory may take; 0: defaultDeepReadBudget(). A file whose
  // sample counts need more is refused (FileError) before its samples are read.
  uint64_t maxMemoryBytes = 0;
  // Called now and then with the fraction of the file read so far, from the reading thread.
  std::function<void(double)> progress;
  // The part to read (0 .. parts - 1; a mipmap's level); one past the last throws FileError.
  int part = 0;
};

// Reads a deep scanline or deep tiled OpenEXR file (level 0 of a tiled one) with its samples
// in any order; returns them sorted front to back, with the file's windows. R, G, B, A are
// taken as premultiplied and made straight RGBA8 (alpha 0 gives colour 0); a missing A means
// opaque; Z is required; other channels are ignored with a note. Volume samples (ZBack > Z)
// are split and merged by OpenEXR's rules until none overlap, each piece a fragment at its
// front depth, so flattening the result is OpenEXR's flattening (a note counts them).
// Truncated, corrupt or hostile files, NaN or negative depths throw FileError naming the path.
DeepImage readDeepExr(const std::filesystem::path& path, DeepReadReport* report = nullptr,
                      const DeepReadOptions& options = {});

// readDeepExr with the geometry: normals (eye space, octahedral) beside the returned image's
// fragments, sorted with them; empty when the file has no N.X, N.Y, N.Z or no capture camera
// (or has volume samples, whose pieces have no normal of their own), with a note saying why.
// report->camera holds the capture camera when there is one.
DeepImage readDeepExr(const std::filesystem::path& path, std::vector<uint32_t>& normals,
                      DeepReadReport* report = nullptr, const DeepReadOptions& options = {});

// The same file as float samples in the file's order, volume samples kept; depths are checked
// as above, -0 reads as 0, and a ZBack below Z or not finite reads as Z.
DeepSamples readDeepExrSamples(const std::filesystem::path& path, DeepReadReport* report = nullptr,
                               const DeepReadOptions& options = {});

// Only the sample counts, a row at a time (row y of the data window, first x first): what
// `info` and `stats` need, in memory that does not grow with the samples.
void readDeepExrCounts(const std::filesystem::path& path,
                       const std::function<void(int y, std::span<const uint32_t> row)>& onRow,
                       DeepReadReport* report = nullptr, const DeepReadOptions& options = {});

// Composites every pixel of the file over background, a band of rows at a time in float from
// the samples as the file has them (volume samples split by OpenEXR's rules, then `over` front
// to back): no 8-bit rounding, memory bounded by the output image. The image covers the data
// window; report->dataWindow and displayWindow say where it sits.
Image flattenDeepExr(const std::filesystem::path& path, glm::vec4 background,
                     DeepReadReport* report = nullptr, const DeepReadOptions& options = {});

// One pixel's samples composited over background: volume samples split and merged by
// OpenEXR's rules, then `over` front to back (samples at one depth in the given order, as a
// renderer's fragments are), in premultiplied float.
glm::vec4 flattenSamples(std::span<const DeepSample> samples, glm::vec4 background);

// Deep merge: every input's samples over the union of their data windows (and of their
// display windows), each pixel made tidy (OpenEXR's rules: volume samples split where samples
// overlap, coincident samples merged, front to back). halfColour is set when every input's is.
DeepSamples mergeDeep(std::span<const DeepSamples> inputs);

}  // namespace deepimage
