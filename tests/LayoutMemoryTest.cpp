// One description of each LFB layout's memory (lfb/LayoutMemory.h) serves both backends: the
// CPU layouts and the GL backend report the same parts with the same bytes on a small scene,
// the GL adding only the tables the GPU alone keeps, and the totals follow from the sizes.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "GlTestSupport.h"
#include "deepimage/DataPaths.h"
#include "deepimage/GlRenderer.h"
#include "deepimage/Lfb.h"
#include "deepimage/SceneLibrary.h"
#include "lfb/LayoutMemory.h"

namespace deepimage {
namespace {

using lfb::LayoutSizes;
using lfb::MemorySide;

// The parts the GPU keeps and the CPU does not, by layout: said here independently of the
// description, so that a part moving sides is noticed.
const std::map<LfbLayout, std::vector<std::string>> kGpuOnly = {
    {LfbLayout::BruteForce, {"locks"}},
    {LfbLayout::LinkedLists, {"counts"}},
    {LfbLayout::LinkedPages, {}},
    {LfbLayout::Linearized, {"scan total", "counts"}},
    {LfbLayout::Coalesced, {"scan total"}}};

std::string describe(const std::vector<MemoryPart>& parts) {
  std::string s;
  for (const MemoryPart& p : parts) s += p.part + "=" + std::to_string(p.bytes) + " ";
  return s;
}

uint64_t total(const std::vector<MemoryPart>& parts) {
  uint64_t sum = 0;
  for (const MemoryPart& p : parts) sum += p.bytes;
  return sum;
}

// The GPU's parts less those the GPU alone keeps, in order; fails on a GPU-only part missing.
std::vector<MemoryPart> withoutGpuOnly(LfbLayout layout, std::vector<MemoryPart> gpu) {
  for (const std::string& name : kGpuOnly.at(layout)) {
    const auto it =
        std::find_if(gpu.begin(), gpu.end(), [&](const MemoryPart& p) { return p.part == name; });
    EXPECT_NE(it, gpu.end()) << toString(layout) << ": no GPU part '" << name << "'";
    if (it != gpu.end()) gpu.erase(it);
  }
  return gpu;
}

TEST(LayoutMemory, PartsFollowFromTheSizes) {
  // 10 pixels, 7 fragments stored: hand-computed bytes for 8-byte fragments.
  const LayoutSizes base{.pixels = 10, .stored = 7};
  LayoutSizes bf = base, ll = base, lp = base, lin = base, cl = base;
  bf.layout = LfbLayout::BruteForce, bf.layers = 2;
  ll.layout = LfbLayout::LinkedLists, ll.capacity = 9;
  lp.layout = LfbLayout::LinkedPages, lp.pageSize = 4, lp.capacity = 5, lp.pagesUsed = 3;
  lin.layout = LfbLayout::Linearized;
  cl.layout = LfbLayout::Coalesced, cl.countSlots = 32, cl.slots = 64;
  const std::vector<std::pair<LayoutSizes, std::string>> expected = {
      {bf, "fragment data=56 unused layers=104 counts=40 locks=40 "},
      {ll, "fragment data=56 next pointers=28 head pointers=40 counts=40 unused allocation=24 "},
      {lp,
       "fragment data=56 page padding=40 next pointers=12 head pointers=40 counts=40 "
       "semaphores=40 unused allocation=72 "},
      {lin, "fragment data=56 offsets=40 scan total=4 counts=40 "},
      {cl, "fragment data=56 block padding=456 counts=128 block offsets=4 scan total=4 "}};
  for (const auto& [sizes, gpu] : expected) {
    SCOPED_TRACE(toString(sizes.layout));
    EXPECT_EQ(describe(layoutMemory(sizes, MemorySide::Gpu)), gpu);
    EXPECT_EQ(describe(layoutMemory(sizes, MemorySide::Cpu)),
              describe(withoutGpuOnly(sizes.layout, layoutMemory(sizes, MemorySide::Gpu))));
  }
  // Fragments of another size scale the data parts only (section 3.5's 16-byte comparison).
  LayoutSizes wide = lin;
  wide.fragmentBytes = 16;
  EXPECT_EQ(describe(layoutMemory(wide, MemorySide::Cpu)), "fragment data=112 offsets=40 ");
  EXPECT_EQ(lfb::coalescedCountSlots(3, 9), 64u);  // 4x16 tiled pixels, two blocks
  EXPECT_EQ(lfb::coalescedCountSlots(2, 8), 32u);
}

// The same small view captured by both backends, each layout: the CPU's memory table is the
// GL's without the GPU-only parts, part for part and byte for byte.
TEST(LayoutMemory, CpuAndGlReportTheSamePartsAndBytes) {
  const Scene scene = makeLibraryScene("tori", DataPaths{});
  ASSERT_FALSE(scene.views.empty());
  const View& view = scene.views.front();
  constexpr int kW = 40, kH = 30;
  GlRenderer& gl = test::sharedGlRenderer();
  for (LfbLayout layout : kAllLfbLayouts) {
    SCOPED_TRACE(toString(layout));
    LfbOptions lo;
    lo.predictedFragments = 64;  // the linked layouts grow and render again on both sides
    lo.bruteForceLayers = 4;     // and the brute force drops some
    RasterOptions raster;
    raster.width = kW;
    raster.height = kH;
    const auto cpu = makeLfb(layout, lo);
    const LfbStats cpuStats = captureLfb(*cpu, scene, view, raster);
    GlRenderOptions go;
    go.width = kW;
    go.height = kH;
    go.layout = layout;
    go.lfb = lo;
    go.readCounts = false;
    const GlFrame frame = gl.capture(scene, view, go);
    ASSERT_GT(cpuStats.fragments, 0u);
    ASSERT_EQ(frame.lfb.fragments, cpuStats.fragments);
    EXPECT_EQ(describe(withoutGpuOnly(layout, frame.lfb.memory)), describe(cpuStats.memory));
    // The GL's total is the CPU's plus the GPU-only tables, a word per pixel each at most.
    EXPECT_EQ(total(frame.lfb.memory) > total(cpuStats.memory), !kGpuOnly.at(layout).empty());
    EXPECT_LE(total(frame.lfb.memory) - total(cpuStats.memory), 2 * 4 * uint64_t(kW * kH) + 4);
  }
}

}  // namespace
}  // namespace deepimage
