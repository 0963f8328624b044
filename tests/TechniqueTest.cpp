// Every resolve technique is exact: on adversarial lists, through every LFB layout, with any
// thread count, its image is bit-identical to the reference resolve.
#include <gtest/gtest.h>

#include <algorithm>
#include <span>

#include "TestScenes.h"
#include "deepimage/Composite.h"
#include "deepimage/Error.h"
#include "deepimage/ReferenceResolve.h"
#include "deepimage/Technique.h"

namespace deepimage::test {
namespace {

// Feeds fragments through the capture protocol, as the rasterizer would.
void feed(Lfb& lfb, int w, int h, const std::vector<PixelFragment>& frags) {
  std::vector<StageTime> stages;
  do {
    lfb.prepare(w, h, stages);
    for (int pass = 0; pass < lfb.passCount(); ++pass) {
      lfb.beginPass(pass, w, h);
      lfb.capture(pass, frags);
      lfb.endPass(pass);
    }
  } while (lfb.needsRerender());
  LfbStats stats;
  lfb.finishCapture(stats);
}

// One pixel per adversarial list: empty, 1, block boundaries, sorted, reverse, all equal,
// equal depths with different colours, few distinct, random, and up to thousands. Lists of
// low alpha (1-4/255) keep their farthest fragments visible, so a misordering deep in a long
// list changes the image's bits.
std::vector<PixelFragment> adversarialImage(int& w, int& h) {
  TestRandom rng(42);
  std::vector<std::vector<Fragment>> lists;
  auto randomList = [&](int n) {
    std::vector<Fragment> l;
    for (int i = 0; i < n; ++i)
      l.push_back({uint32_t(rng.next()) | 0x10000000u, rng.uniform(0.1f, 100.0f)});
    return l;
  };
  for (int n : {0,   1,   2,   3,   7,   8,   9,   15,  16,  17,  31,   32,   33,   63,   64,  65,
                100, 127, 128, 129, 255, 256, 257, 511, 512, 513, 1000, 1023, 1024, 1025, 3000})
    lists.push_back(randomList(n));
  for (int n : {5, 33, 200, 1500}) {
    auto sorted = randomList(n);
    std::sort(sorted.begin(), sorted.end(), [](auto& a, auto& b) { return a.key() < b.key(); });
    lists.push_back(sorted);
    lists.push_back({sorted.rbegin(), sorted.rend()});
    lists.push_back(std::vector<Fragment>(size_t(n), sorted[0]));  // all equal
    std::vector<Fragment> ties;  // one depth, colours differ: the tie-break decides
    for (int i = 0; i < n; ++i) ties.push_back({uint32_t(rng.next()), 2.5f});
    lists.push_back(ties);
    std::vector<Fragment> few;  // three distinct keys
    for (int i = 0; i < n; ++i) few.push_back(sorted[size_t(rng.next() % 3)]);
    lists.push_back(few);
  }
  for (int n : {33, 64, 65, 129, 300, 513, 1025}) {
    std::vector<Fragment> faint;  // alpha 1-4/255: behind 500 of them, 1/150 still shows
    for (int i = 0; i < n; ++i) {
      const uint32_t alpha = 1u + uint32_t(rng.next() % 4);
      faint.push_back(
          {(uint32_t(rng.next()) & 0x00FFFFFFu) | alpha << 24, rng.uniform(0.1f, 100.0f)});
    }
    lists.push_back(faint);
    auto reversed = faint;  // the same, far to near
    std::sort(reversed.begin(), reversed.end(), [](auto& a, auto& b) { return a.key() > b.key(); });
    lists.push_back(reversed);
  }
  w = 8;
  h = int((lists.size() + 7) / 8);
  std::vector<PixelFragment> frags;
  for (uint32_t p = 0; p < lists.size(); ++p)
    for (const Fragment& f : lists[p]) frags.push_back({p, f});
  return frags;
}

// The input's lists, pixel by pixel, sorted by key (the total order): what any LFB must hold.
std::vector<std::vector<Fragment>> sortedLists(const std::vector<PixelFragment>& frags, int w,
                                               int h) {
  std::vector<std::vector<Fragment>> lists(size_t(w) * size_t(h));
  for (const PixelFragment& f : frags) lists[f.pixel].push_back(f.fragment);
  for (auto& l : lists)
    std::sort(l.begin(), l.end(), [](auto& a, auto& b) { return a.key() < b.key(); });
  return lists;
}

// The expected image, from the fragments fed in and not from what an LFB captured (a capture
// that loses or reorders fragments must not hide in its own expectation): each sorted list,
// its nearest maxFrags when capped, composited by the project's compositing functions.
Image reference(const std::vector<PixelFragment>& frags, int w, int h, glm::vec4 bg,
                CompositeOperator op, uint32_t maxFrags = 0) {
  const auto lists = sortedLists(frags, w, h);
  Image out(w, h);
  for (size_t p = 0; p < lists.size(); ++p) {
    std::span<const Fragment> list(lists[p]);
    if (maxFrags && list.size() > maxFrags) list = list.first(maxFrags);
    out.pixels[p] =
        op == CompositeOperator::Over ? compositeOver(list, bg) : compositeUnder(list, bg);
  }
  return out;
}

// The faint lists are there to bite: exchanging the two farthest fragments of each faint list
// up to 513 long (12 lists, all longer than 32) changes the image, over and under. (Behind
// 1025 of them, such a swap moves a pixel by less than a float's rounding.)
TEST(Technique, AdversarialListsShowAMisorderingDeepInALongList) {
  int w = 0, h = 0;
  const auto frags = adversarialImage(w, h);
  const glm::vec4 bg(0.1f, 0.2f, 0.3f, 1.0f);
  size_t shown = 0;
  for (const auto& sorted : sortedLists(frags, w, h)) {
    if (sorted.size() <= 32 || sorted[sorted.size() - 1] == sorted[sorted.size() - 2]) continue;
    auto swapped = sorted;
    std::swap(swapped[swapped.size() - 1], swapped[swapped.size() - 2]);
    shown += compositeOver(swapped, bg) != compositeOver(sorted, bg) &&
             compositeUnder(swapped, bg) != compositeUnder(sorted, bg);
  }
  EXPECT_GE(shown, 12u);
}

TEST(Technique, AdversarialListsResolveExactlyWithEveryTechniqueAndLayout) {
  int w = 0, h = 0;
  const auto frags = adversarialImage(w, h);
  const glm::vec4 bg(0.1f, 0.2f, 0.3f, 1.0f);
  for (LfbLayout layout : kAllLfbLayouts) {
    LfbOptions lo;
    lo.bruteForceLayers = 3000;
    for (CompositeOperator op : {CompositeOperator::Over, CompositeOperator::Under}) {
      const Image expected = reference(frags, w, h, bg, op);
      auto lfb = makeLfb(layout, lo);
      feed(*lfb, w, h, frags);
      for (const Technique& t : test::exactTechniques()) {
        SCOPED_TRACE(std::string(toString(layout)) + " " + t.name());
        ResolveOptions ro;
        ro.technique = t;
        ro.op = op;
        for (int threads : {1, 2}) {
          // RBS-G sorts inside the LFB: capture again so every run starts unsorted.
          if (t.sort == SortKind::RegisterBlockGlobal) feed(*lfb, w, h, frags);
          ro.threads = threads;
          ResolveStats stats;
          const Image image = resolveLfb(*lfb, bg, ro, &stats);
          ASSERT_TRUE(image.pixels == expected.pixels) << "threads " << threads;
          EXPECT_EQ(stats.droppedFragments, 0u);
        }
      }
    }
  }
}

// PRESORT's templates must apply to be tested: one 16x16 tile whose every pixel holds 40
// fragments in the centre's depth order (each pixel's depths shifted alike, colours its own),
// and a quarter of the pixels in another order, where the template fails and the sort runs.
std::vector<PixelFragment> coherentTile(int& w, int& h) {
  TestRandom rng(7);
  w = h = 16;
  std::vector<float> depths(40);
  for (float& d : depths) d = rng.uniform(1.0f, 50.0f);
  std::vector<PixelFragment> frags;
  for (uint32_t p = 0; p < uint32_t(w * h); ++p)
    for (size_t i = 0; i < depths.size(); ++i) {
      const bool reordered = p % 4 == 1;
      const float d = depths[reordered ? depths.size() - 1 - i : i] + 0.01f * float(p);
      frags.push_back({p, {(uint32_t(rng.next()) & 0x00FFFFFFu) | 0x30000000u, d}});
    }
  return frags;
}

TEST(Technique, PresortTemplatesApplyAndStayExact) {
  int w = 0, h = 0;
  const auto frags = coherentTile(w, h);
  const glm::vec4 bg(0.1f, 0.2f, 0.3f, 1.0f);
  for (LfbLayout layout : kAllLfbLayouts) {
    LfbOptions lo;
    lo.bruteForceLayers = 64;
    auto lfb = makeLfb(layout, lo);
    for (CompositeOperator op : {CompositeOperator::Over, CompositeOperator::Under}) {
      const Image expected = reference(frags, w, h, bg, op);
      for (const Technique& t : test::exactTechniques()) {
        if (!t.presort) continue;
        SCOPED_TRACE(std::string(toString(layout)) + " " + t.name());
        feed(*lfb, w, h, frags);  // RBS-G sorts in place: start from a fresh capture
        ResolveOptions ro;
        ro.technique = t;
        ro.op = op;
        ResolveStats stats;
        const Image image = resolveLfb(*lfb, bg, ro, &stats);
        ASSERT_TRUE(image.pixels == expected.pixels);
        EXPECT_GT(stats.presortedPixels, uint64_t(w * h / 2));  // the templates applied
        EXPECT_LT(stats.presortedPixels, uint64_t(w * h));      // and failed where they must
      }
    }
  }
}

TEST(Technique, MaxFragsKeepsTheNearestAndCountsTheRest) {
  int w = 0, h = 0;
  const auto frags = adversarialImage(w, h);
  const glm::vec4 bg(0, 0, 0, 1);
  for (LfbLayout layout : kAllLfbLayouts) {
    LfbOptions lo;
    lo.bruteForceLayers = 3000;
    auto lfb = makeLfb(layout, lo);
    feed(*lfb, w, h, frags);
    const Image expected = reference(frags, w, h, bg, CompositeOperator::Over, 64);
    uint64_t overPixels = 0, overFragments = 0;
    for (const auto& list : sortedLists(frags, w, h))
      if (list.size() > 64) ++overPixels, overFragments += list.size() - 64;
    for (const char* name :
         {"BASE-IS", "BMA-IMS", "BMA-RBS-L", "RBS-G", "RBS-G+PRESORT", "BASE-RBS-L+PRESORT"}) {
      SCOPED_TRACE(std::string(toString(layout)) + " " + name);
      feed(*lfb, w, h, frags);  // RBS-G sorts in place: start from a fresh capture
      ResolveOptions ro;
      ro.technique = parseTechnique(name);
      ro.maxFrags = 64;
      ResolveStats stats;
      const Image image = resolveLfb(*lfb, bg, ro, &stats);
      ASSERT_TRUE(image.pixels == expected.pixels);
      EXPECT_EQ(stats.droppedPixels, overPixels);
      EXPECT_EQ(stats.droppedFragments, overFragments);
    }
  }
}

TEST(Technique, EarlyExitIsOptInAndOnlyFrontToBack) {
  int w = 0, h = 0;
  const auto frags = adversarialImage(w, h);
  auto lfb = makeLfb(LfbLayout::Linearized);
  feed(*lfb, w, h, frags);
  ResolveOptions ro;
  ro.earlyExitVisibility = 0.01f;
  EXPECT_THROW(resolveLfb(*lfb, glm::vec4(0, 0, 0, 1), ro), Error);  // over: refused
  ro.op = CompositeOperator::Under;
  const Image approx = resolveLfb(*lfb, glm::vec4(0, 0, 0, 1), ro);
  const Image exact = reference(frags, w, h, glm::vec4(0, 0, 0, 1), CompositeOperator::Under);
  // Stopping below 1% visibility moves no channel by more than 1%.
  for (size_t p = 0; p < exact.pixels.size(); ++p)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(approx.pixels[p][c], exact.pixels[p][c], 0.0101f);
}

TEST(Technique, NamesRoundTrip) {
  for (const Technique& t : test::exactTechniques()) EXPECT_EQ(parseTechnique(t.name()), t);
  EXPECT_EQ(parseTechnique("bma-rbs-l").name(), "BMA-RBS-L");
  EXPECT_THROW(parseTechnique("BMA-QS"), Error);
  EXPECT_EQ(bmaInterval(1), 0u);
  EXPECT_EQ(bmaInterval(8), 0u);
  EXPECT_EQ(bmaInterval(9), 1u);
  EXPECT_EQ(bmaInterval(33), 3u);
}

}  // namespace
}  // namespace deepimage::test
