// The five LFB layouts on hand-made fragment streams: contents, memory accounting checked by
// hand, the coalesced layout's padding, overflow, re-rendering and the memory budget.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "TestScenes.h"
#include "deepimage/Error.h"
#include "deepimage/Lfb.h"
#include "deepimage/ReferenceResolve.h"
#include "lfb/TilesIndex.h"

namespace deepimage::test {
namespace {

// Runs the capture protocol by hand, as the rasterizer would, with the same fragments in
// every pass. Returns the stats.
LfbStats feed(Lfb& lfb, int w, int h, const std::vector<PixelFragment>& frags) {
  std::vector<StageTime> stages;
  for (int attempt = 0;; ++attempt) {
    lfb.prepare(w, h, stages);
    for (int pass = 0; pass < lfb.passCount(); ++pass) {
      lfb.beginPass(pass, w, h);
      // Several small batches, as several threads would deliver them; a counting pass gets
      // one-pixel runs.
      for (size_t i = 0; i < frags.size(); i += 7) {
        const auto batch = std::span(frags).subspan(i, std::min<size_t>(7, frags.size() - i));
        if (lfb.passCountsOnly(pass)) {
          std::vector<PixelRun> runs;
          for (const PixelFragment& pf : batch) runs.push_back({pf.pixel, 1});
          lfb.countRuns(pass, runs);
        } else {
          lfb.capture(pass, batch);
        }
      }
      lfb.endPass(pass);
    }
    if (!lfb.needsRerender()) break;
  }
  LfbStats stats;
  lfb.finishCapture(stats);
  stats.memory = lfb.memory();
  return stats;
}

// counts[p] fragments for pixel p, depths shuffled.
std::vector<PixelFragment> syntheticFragments(const std::vector<uint32_t>& counts, uint64_t seed) {
  TestRandom rng(seed);
  std::vector<PixelFragment> frags;
  for (uint32_t p = 0; p < counts.size(); ++p)
    for (uint32_t i = 0; i < counts[p]; ++i)
      frags.push_back({p, Fragment{uint32_t(rng.next()), rng.uniform(0.5f, 9.0f)}});
  for (size_t i = frags.size(); i > 1; --i) std::swap(frags[i - 1], frags[rng.next() % i]);
  return frags;
}

std::multiset<uint64_t> keysOf(const DeepImage& d, size_t p) {
  std::multiset<uint64_t> s;
  for (const Fragment& f : d.pixel(p)) s.insert(f.key());
  return s;
}

uint64_t part(const std::vector<MemoryPart>& memory, const std::string& name) {
  for (const MemoryPart& m : memory)
    if (m.part == name) return m.bytes;
  ADD_FAILURE() << "no memory part " << name;
  return 0;
}

uint64_t total(const std::vector<MemoryPart>& memory) {
  uint64_t t = 0;
  for (const MemoryPart& m : memory) t += m.bytes;
  return t;
}

TEST(Lfb, EveryLayoutStoresExactlyTheFragmentsGiven) {
  const int w = 13, h = 11;  // not multiples of the 2x8 tiles or 32-pixel blocks
  std::vector<uint32_t> counts(size_t(w * h));
  TestRandom rng(1);
  for (auto& c : counts) c = uint32_t(rng.next() % 40) * (rng.next() % 3 != 0);
  const auto frags = syntheticFragments(counts, 2);
  for (LfbLayout layout : kAllLfbLayouts) {
    LfbOptions o;
    o.bruteForceLayers = 64;
    const auto lfb = makeLfb(layout, o);
    const LfbStats stats = feed(*lfb, w, h, frags);
    EXPECT_EQ(stats.fragments, frags.size()) << toString(layout);
    const DeepImage d = lfb->toDeepImage();
    std::vector<std::multiset<uint64_t>> expected(counts.size());
    for (const PixelFragment& f : frags) expected[f.pixel].insert(f.fragment.key());
    for (size_t p = 0; p < counts.size(); ++p) {
      ASSERT_EQ(lfb->count(p), counts[p]) << toString(layout) << " pixel " << p;
      ASSERT_EQ(keysOf(d, p), expected[p]) << toString(layout) << " pixel " << p;
    }
  }
}

TEST(Lfb, MemoryMatchesHandComputedSizes) {
  const int w = 16, h = 8;  // 128 pixels, 4 coalesced blocks
  const uint64_t pixels = 128;
  std::vector<uint32_t> counts(pixels, 3);
  counts[5] = 10;
  const auto frags = syntheticFragments(counts, 3);
  const uint64_t n = frags.size();  // 127 * 3 + 10 = 391
  ASSERT_EQ(n, 391u);

  {
    const auto lfb = makeLfb(LfbLayout::Linearized);
    const auto m = feed(*lfb, w, h, frags).memory;
    EXPECT_EQ(part(m, "fragment data"), n * 8);
    EXPECT_EQ(part(m, "offsets"), pixels * 4);
    EXPECT_EQ(total(m), n * 8 + pixels * 4);
  }
  {
    LfbOptions o;
    o.predictedFragments = n;  // exact prediction: no spare nodes
    const auto lfb = makeLfb(LfbLayout::LinkedLists, o);
    const auto m = feed(*lfb, w, h, frags).memory;
    EXPECT_EQ(part(m, "fragment data"), n * 8);
    EXPECT_EQ(part(m, "next pointers"), n * 4);
    EXPECT_EQ(part(m, "head pointers"), pixels * 4);
    EXPECT_EQ(part(m, "unused allocation"), 0u);
  }
  {
    LfbOptions o;
    o.bruteForceLayers = 10;
    const auto lfb = makeLfb(LfbLayout::BruteForce, o);
    const auto m = feed(*lfb, w, h, frags).memory;
    EXPECT_EQ(part(m, "fragment data") + part(m, "unused layers"), pixels * 10 * 8);
    EXPECT_EQ(part(m, "counts"), pixels * 4);
  }
  {
    LfbOptions o;
    o.pageSize = 4;
    o.predictedFragments = 1;  // forces growth to exactly the pages needed
    const auto lfb = makeLfb(LfbLayout::LinkedPages, o);
    const auto m = feed(*lfb, w, h, frags).memory;
    const uint64_t pages = 127 * 1 + 3;  // ceil(3/4) = 1 each, ceil(10/4) = 3
    EXPECT_EQ(part(m, "fragment data"), n * 8);
    EXPECT_EQ(part(m, "page padding"), (pages * 4 - n) * 8);
    EXPECT_EQ(part(m, "next pointers"), pages * 4);
    EXPECT_EQ(part(m, "unused allocation"), 0u);
  }
}

TEST(Lfb, LinkedListsCostAQuarterMoreThanLinearizedFor16ByteFragments) {
  // Section 3.5: with 16-byte fragments a 4-byte next pointer per fragment adds 25%.
  const int w = 32, h = 16;
  const std::vector<uint32_t> counts(size_t(w * h), 48);
  const auto frags = syntheticFragments(counts, 4);
  LfbOptions o;
  o.predictedFragments = frags.size();
  const auto ll = makeLfb(LfbLayout::LinkedLists, o);
  const auto lin = makeLfb(LfbLayout::Linearized, o);
  feed(*ll, w, h, frags);
  feed(*lin, w, h, frags);
  const double ratio = double(total(ll->memoryFor(16))) / double(total(lin->memoryFor(16)));
  EXPECT_NEAR(ratio, 1.25, 0.01);
  // With the 8-byte OIT fragment the pointer weighs half as much again.
  EXPECT_NEAR(double(total(ll->memory())) / double(total(lin->memory())), 1.5, 0.02);
}

TEST(Lfb, CoalescedPadsEachBlockToItsLongestList) {
  // A 4x8 viewport is exactly one 32-pixel block of two 2x8 tiles.
  const int w = 4, h = 8;
  std::vector<uint32_t> counts(32, 1);
  counts[0] = 5;
  const auto frags = syntheticFragments(counts, 5);
  const auto lfb = makeLfb(LfbLayout::Coalesced);
  const LfbStats stats = feed(*lfb, w, h, frags);
  EXPECT_EQ(stats.fragments, 36u);
  EXPECT_EQ(stats.allocatedFragments, 5u * 32u);
  EXPECT_EQ(part(stats.memory, "block padding"), (160u - 36u) * 8u);
  EXPECT_EQ(part(stats.memory, "block offsets"), 4u);

  // Two blocks with different maxima: the second block's lists start after 32 * 5 slots.
  std::vector<uint32_t> two(64, 0);
  two[0] = 5;
  two[40] = 2;  // pixel (0, 10) lies in the second row of tiles
  const auto lfb2 = makeLfb(LfbLayout::Coalesced);
  const LfbStats s2 = feed(*lfb2, 4, 16, syntheticFragments(two, 6));
  EXPECT_EQ(s2.allocatedFragments, 32u * 5u + 32u * 2u);
}

TEST(Lfb, TilesIndexIsABijectionInTwoByEightTiles) {
  const lfb::TiledViewport vp(7, 13);  // padded to 8 x 16
  EXPECT_EQ(vp.width, 8);
  EXPECT_EQ(vp.height, 16);
  std::vector<int> seen(size_t(vp.pixels()), 0);
  for (uint32_t y = 0; y < uint32_t(vp.height); ++y)
    for (uint32_t x = 0; x < uint32_t(vp.width); ++x) ++seen[lfb::tilesIndex(vp, x, y)];
  for (int s : seen) EXPECT_EQ(s, 1);
  // Within a tile, rows of two; the next tile to the right follows after 16.
  EXPECT_EQ(lfb::tilesIndex(vp, 0, 0), 0u);
  EXPECT_EQ(lfb::tilesIndex(vp, 1, 0), 1u);
  EXPECT_EQ(lfb::tilesIndex(vp, 0, 1), 2u);
  EXPECT_EQ(lfb::tilesIndex(vp, 1, 7), 15u);
  EXPECT_EQ(lfb::tilesIndex(vp, 2, 0), 16u);
  EXPECT_EQ(lfb::tilesIndex(vp, 0, 8), 8u * 8u);
}

TEST(Lfb, ShortPredictionsGrowAndRenderAgainWithTheSameResult) {
  const int w = 20, h = 10;
  std::vector<uint32_t> counts(size_t(w * h));
  TestRandom rng(7);
  for (auto& c : counts) c = uint32_t(rng.next() % 30);
  const auto frags = syntheticFragments(counts, 8);
  for (LfbLayout layout : {LfbLayout::LinkedLists, LfbLayout::LinkedPages}) {
    LfbOptions o;
    o.predictedFragments = 16;
    const auto lfb = makeLfb(layout, o);
    // Through the real rasterizer path: captureLfb reports the re-render.
    const Scene s = triangleScene({{0, 0, 0}, {float(w), 0, 0}, {0, float(h), 0}}, {0, 1, 2});
    RasterOptions r;
    r.width = w;
    r.height = h;
    const LfbStats viaRaster = captureLfb(*lfb, s, pixelView(w, h), r);
    EXPECT_GE(viaRaster.rerenders, 1u) << toString(layout);
    // And by hand, with a stream deep enough to overflow again from a small allocation.
    const auto small = makeLfb(layout, o);
    feed(*small, w, h, frags);
    const DeepImage d = small->toDeepImage();
    EXPECT_EQ(d.fragmentCount(), frags.size()) << toString(layout);
    for (size_t p = 0; p < counts.size(); ++p) ASSERT_EQ(d.count(p), counts[p]);
  }
}

TEST(Lfb, MemoryBudgetBelowNeedIsAClearError) {
  const int w = 64, h = 64;
  const std::vector<uint32_t> counts(size_t(w * h), 20);
  const auto frags = syntheticFragments(counts, 9);
  for (LfbLayout layout : kAllLfbLayouts) {
    LfbOptions o;
    o.maxMemoryBytes = 64 * 1024;  // 81,920 fragments need 640 KiB
    o.predictedFragments = frags.size();
    const auto lfb = makeLfb(layout, o);
    try {
      feed(*lfb, w, h, frags);
      ADD_FAILURE() << toString(layout) << " ignored the budget";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("--max-memory"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(toString(layout)), std::string::npos) << e.what();
    }
  }
}

TEST(Lfb, BruteForceDropsAndCountsButKeepsTheNearest) {
  const int w = 6, h = 5;
  const std::vector<uint32_t> counts(size_t(w * h), 9);
  const auto frags = syntheticFragments(counts, 10);
  LfbOptions o;
  o.bruteForceLayers = 4;
  const auto lfb = makeLfb(LfbLayout::BruteForce, o);
  const LfbStats stats = feed(*lfb, w, h, frags);
  EXPECT_EQ(stats.droppedFragments, uint64_t(w * h * 5));
  EXPECT_EQ(stats.droppedPixels, uint64_t(w * h));
  EXPECT_EQ(stats.fragments, uint64_t(w * h * 4));
  const DeepImage d = lfb->toDeepImage();
  std::vector<std::vector<uint64_t>> all(size_t(w * h));
  for (const PixelFragment& f : frags) all[f.pixel].push_back(f.fragment.key());
  for (size_t p = 0; p < all.size(); ++p) {
    std::sort(all[p].begin(), all[p].end());
    const std::multiset<uint64_t> nearest(all[p].begin(), all[p].begin() + 4);
    ASSERT_EQ(keysOf(d, p), nearest) << "pixel " << p;
  }
}

TEST(Lfb, ParsesLayoutNames) {
  EXPECT_EQ(parseLfbLayout("coalesced"), LfbLayout::Coalesced);
  EXPECT_EQ(parseLfbLayout("ll"), LfbLayout::LinkedLists);
  EXPECT_THROW(parseLfbLayout("octree"), Error);
}

}  // namespace
}  // namespace deepimage::test
