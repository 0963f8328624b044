#pragma once
// The layered fragment buffer (thesis chapter 3 and section 6.4): the deep image in memory while
// it is captured. Five layouts behind one interface. Each is a concurrent data structure fed by
// the rasterizer's worker threads, as the thesis builds them on a GPU: atomic global counters,
// per-pixel locks (linked pages), count and pack passes with a parallel prefix sum. Where the
// GPU needs a per-pixel atomic (a list head, an offset) the CPU does not: each pixel belongs
// to one thread per pass (CaptureSink.h), and a plain increment measured faster.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "deepimage/CaptureSink.h"
#include "deepimage/DeepImage.h"
#include "deepimage/Rasterizer.h"

namespace deepimage {

enum class LfbLayout { BruteForce, LinkedLists, LinkedPages, Linearized, Coalesced };

inline constexpr LfbLayout kAllLfbLayouts[] = {LfbLayout::BruteForce, LfbLayout::LinkedLists,
                                               LfbLayout::LinkedPages, LfbLayout::Linearized,
                                               LfbLayout::Coalesced};

const char* toString(LfbLayout layout);  // "brute-force", "linked-lists", ...
// Accepts the names of toString and the short forms bf, ll, lp, l, cl; throws Error otherwise.
LfbLayout parseLfbLayout(const std::string& name);

struct LfbOptions {
  uint32_t bruteForceLayers = 32;  // brute force: fixed layers per pixel
  uint32_t pageSize = 4;           // linked pages: fragments per page (the thesis uses 4 to 6)
  // Linked lists and pages allocate before they render: this many fragments (0: an estimate
  // of 8 per pixel, or what the previous frame needed). Short predictions grow and re-render.
  uint64_t predictedFragments = 0;
  uint64_t maxMemoryBytes = 0;  // 0: no budget
};

struct MemoryPart {
  std::string part;  // "fragment data", "head pointers", "next pointers", "offsets", ...
  uint64_t bytes = 0;
};

struct LfbStats {
  LfbLayout layout = LfbLayout::Linearized;
  std::vector<StageTime> stages;  // zero tables, geometry, count render, prefix sums, ...
  std::vector<MemoryPart> memory;
  uint64_t fragments = 0;           // stored
  uint64_t droppedFragments = 0;    // brute force beyond its layers
  uint64_t droppedPixels = 0;       // pixels that lost fragments
  uint32_t rerenders = 0;           // allocations that were short and rendered again
  uint64_t allocatedFragments = 0;  // capacity in fragments, including padding
  RasterStats raster;               // of the last render

  uint64_t memoryBytes() const;
  double totalMs() const;
};

// What every layout offers once captured. Pixels are row-major, row 0 at the top.
class Lfb : public CaptureSink {
 public:
  virtual LfbLayout layout() const = 0;
  int width() const { return mWidth; }
  int height() const { return mHeight; }
  size_t pixelCount() const { return size_t(mWidth) * size_t(mHeight); }

  virtual uint32_t count(size_t pixel) const = 0;
  // Appends the pixel's fragments, in the layout's storage order, to out.
  virtual void load(size_t pixel, std::vector<Fragment>& out) const = 0;
  virtual uint64_t fragmentCount() const = 0;
  // The resolve's read path: writes min(count, capacity) of the pixel's fragments as 64-bit
  // keys (Fragment's bytes read as one little-endian word are its key), in storage order, and
  // returns the pixel's full count.
  virtual uint32_t loadKeys(size_t pixel, uint64_t* out, uint32_t capacity) const = 0;
  // The pixel's fragments where they lie in LFB memory, as contiguous keys, for techniques that
  // sort in place (RBS-G); null for layouts whose lists are not contiguous.
  virtual uint64_t* keysInPlace(size_t /*pixel*/) { return nullptr; }
  // The bytes of each part for the current frame, and what they would be with fragments of
  // another size (section 3.5 compares layouts for 16-byte fragments).
  std::vector<MemoryPart> memory() const { return memoryFor(sizeof(Fragment)); }
  virtual std::vector<MemoryPart> memoryFor(uint32_t fragmentBytes) const = 0;
  // Every pixel's fragments in storage order; fragment multisets equal across layouts.
  DeepImage toDeepImage() const;

  // Geometry capture (CaptureSink.h): each fragment's eye-space normal (Octahedral.h, 4 bytes)
  // kept in an array parallel to the layout's fragment data. Off by default, and off the
  // layouts store, sort and resolve exactly as before; set it before captureLfb().
  void setGeometryCapture(bool on) { mGeometry = on; }
  bool capturesGeometry() const override { return mGeometry; }
  // The pixel's normals, appended in the order load() gives its fragments (geometry capture).
  virtual void loadNormals(size_t pixel, std::vector<uint32_t>& out) const = 0;
  // toDeepImage() with the normals, normals[i] beside fragments()[i]; throws Error when the
  // capture kept none.
  DeepImage toDeepImage(std::vector<uint32_t>& normals) const;

  // Capture protocol, driven by captureLfb(): set up for a frame, then after the render say
  // whether the allocation was short (the LFB has then resized itself for the next try).
  virtual void prepare(int width, int height, std::vector<StageTime>& stages) = 0;
  virtual bool needsRerender() { return false; }
  virtual void finishCapture(LfbStats& stats) = 0;

 protected:
  int mWidth = 0;
  int mHeight = 0;
  bool mGeometry = false;
};

std::unique_ptr<Lfb> makeLfb(LfbLayout layout, const LfbOptions& options = {});

// Renders the view into the LFB, re-rendering while a predicted allocation is short. Throws
// Error when the memory budget cannot hold the frame.
LfbStats captureLfb(Lfb& lfb, const Scene& scene, const View& view, const RasterOptions& raster);

}  // namespace deepimage
