// Every sort kernel of src/sort must order keys exactly like std::sort, on lists built to hit
// their corner cases: block and size-class boundaries, presorted and reversed input (insertion
// sort's best and worst cases), duplicates, and equal depths whose colours break the tie.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <ostream>
#include <random>
#include <string>
#include <vector>

#include "deepimage/Fragment.h"
#include "sort/SortKernels.h"

namespace deepimage::sort {

// Parameter names in gtest's failure messages.
void PrintTo(Isa isa, std::ostream* os) {
  *os << isaName(isa);
}

namespace {

using Keys = std::vector<uint64_t>;

struct Case {
  std::string name;
  Keys keys;
};

uint64_t fragmentKey(float depth, uint32_t rgba) {
  return Fragment{rgba, depth}.key();
}

// Random fragment keys: depths in [0.1, 100), random colours.
Keys randomKeys(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<float> depth(0.1f, 100.0f);
  Keys keys(static_cast<size_t>(n));
  for (uint64_t& k : keys) k = fragmentKey(depth(rng), uint32_t(rng()));
  return keys;
}

std::vector<Case> makeCases(const std::vector<int>& sizes, bool fullRange) {
  std::mt19937_64 rng(20150901);
  std::vector<Case> cases;
  for (int n : sizes) {
    const std::string at = "/" + std::to_string(n);
    Keys random = randomKeys(n, rng);
    cases.push_back({"random" + at, random});
    Keys sorted = random;
    std::sort(sorted.begin(), sorted.end());
    cases.push_back({"sorted" + at, sorted});
    cases.push_back({"reverse" + at, Keys(sorted.rbegin(), sorted.rend())});
    cases.push_back({"allEqual" + at, Keys(size_t(n), fragmentKey(2.5f, 0x80ff00ffu))});
    Keys few(static_cast<size_t>(n));
    for (uint64_t& k : few) k = fragmentKey(1.0f + float(rng() % 3), 0x11223344u);
    cases.push_back({"fewDistinct" + at, few});
    Keys organ(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i)
      organ[size_t(i)] = fragmentKey(1.0f + float(std::min(i, n - 1 - i)), 7u);
    cases.push_back({"organPipe" + at, organ});
    // One depth, colours alone decide the order: the key's low half must be compared too.
    Keys sameDepth(static_cast<size_t>(n));
    for (uint64_t& k : sameDepth) k = fragmentKey(3.0f, uint32_t(rng()));
    cases.push_back({"equalDepthColours" + at, sameDepth});
    // Sorted runs of an odd length straddling the 32-key blocks, descending between runs.
    Keys saw(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i)
      saw[size_t(i)] = fragmentKey(float(1000 - i / 17) + float(i % 17) * 0.01f, 0u);
    cases.push_back({"sawtooth" + at, saw});
    // The extremes of the allowed range: 0 and INT64_MAX (which ties with the SIMD padding).
    Keys extremes(static_cast<size_t>(n));
    for (uint64_t& k : extremes) {
      const uint64_t r = rng() >> 1;
      k = r % 5 == 0 ? 0 : r % 5 == 1 ? uint64_t(INT64_MAX) : r;
    }
    cases.push_back({"extremes" + at, extremes});
    if (fullRange) {
      // Scalar kernels take any uint64_t, the top bit included.
      Keys any(static_cast<size_t>(n));
      for (uint64_t& k : any) k = rng() % 3 == 0 ? UINT64_MAX : rng();
      cases.push_back({"fullRange" + at, any});
    }
  }
  return cases;
}

const std::vector<int> kSizes = {
    0,   1,   2,   3,   4,   5,   6,   7,    8,    9,    12,   15,   16,   17,   20,  24,  31,
    32,  33,  34,  35,  36,  37,  40,  47,   48,   49,   63,   64,   65,   96,   100, 127, 128,
    129, 255, 256, 257, 511, 512, 513, 1000, 1023, 1024, 1025, 1056, 2047, 2049, 5000};

const std::vector<Case>& cases() {
  static const std::vector<Case> all = makeCases(kSizes, false);
  return all;
}

const std::vector<Case>& fullRangeCases() {
  static const std::vector<Case> all = makeCases(kSizes, true);
  return all;
}

Keys stdSorted(Keys keys) {
  std::sort(keys.begin(), keys.end());
  return keys;
}

template <class SortFn>
void expectSortsLikeStd(const std::vector<Case>& list, SortFn sortFn) {
  for (const Case& c : list) {
    SCOPED_TRACE(c.name);
    Keys keys = c.keys;
    Keys scratch(keys.size() + 1);
    sortFn(keys.data(), int(keys.size()), scratch.data());
    ASSERT_EQ(keys, stdSorted(c.keys));
  }
}

TEST(SortKernels, InsertionSort) {
  expectSortsLikeStd(fullRangeCases(), [](uint64_t* k, int n, uint64_t*) { insertionSort(k, n); });
}

TEST(SortKernels, MergeSort) {
  expectSortsLikeStd(fullRangeCases(), [](uint64_t* k, int n, uint64_t* s) { mergeSort(k, n, s); });
}

TEST(SortKernels, ShellSort) {
  expectSortsLikeStd(fullRangeCases(), [](uint64_t* k, int n, uint64_t*) { shellSort(k, n); });
}

TEST(SortKernels, HeapSort) {
  expectSortsLikeStd(fullRangeCases(), [](uint64_t* k, int n, uint64_t*) { heapSort(k, n); });
}

TEST(SortKernels, InsertionMergeSort) {
  expectSortsLikeStd(fullRangeCases(),
                     [](uint64_t* k, int n, uint64_t* s) { insertionMergeSort(k, n, s); });
}

// RS for every list length its network can take, with every pattern at that length.
template <int kMax>
void expectRegisterSortAllLengths() {
  std::vector<int> sizes;
  for (int n = 0; n <= kMax; ++n) sizes.push_back(n);
  for (const Case& c : makeCases(sizes, true)) {
    SCOPED_TRACE(c.name);
    // Guard keys either side catch a write outside [0, n).
    Keys buffer(c.keys.size() + 2, 0x5a5a5a5a5a5a5a5aull);
    std::copy(c.keys.begin(), c.keys.end(), buffer.begin() + 1);
    registerSort<kMax>(buffer.data() + 1, int(c.keys.size()));
    EXPECT_EQ(buffer.front(), 0x5a5a5a5a5a5a5a5aull);
    EXPECT_EQ(buffer.back(), 0x5a5a5a5a5a5a5a5aull);
    ASSERT_EQ(Keys(buffer.begin() + 1, buffer.end() - 1), stdSorted(c.keys));
  }
}

TEST(SortKernels, RegisterSort8) {
  expectRegisterSortAllLengths<8>();
}
TEST(SortKernels, RegisterSort16) {
  expectRegisterSortAllLengths<16>();
}
TEST(SortKernels, RegisterSort32) {
  expectRegisterSortAllLengths<32>();
}
TEST(SortKernels, RegisterSort4) {
  expectRegisterSortAllLengths<4>();
}

class BlockSortIsa : public testing::TestWithParam<Isa> {
 protected:
  void SetUp() override {
    if (!isaSupported(GetParam()))
      GTEST_SKIP() << "this CPU lacks " << isaName(GetParam()) << ", path not tested";
  }
};

// Every block of kBlock keys, and the partial last one, ends sorted, and nothing outside the list
// is touched (the SIMD paths use masked loads and stores for partial blocks).
TEST_P(BlockSortIsa, SortsEachBlock) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    const size_t n = c.keys.size();
    Keys buffer(n + 2, 0x5a5a5a5a5a5a5a5aull);
    std::copy(c.keys.begin(), c.keys.end(), buffer.begin() + 1);
    blockSort(buffer.data() + 1, int(n), GetParam());
    ASSERT_EQ(buffer.front(), 0x5a5a5a5a5a5a5a5aull);
    ASSERT_EQ(buffer.back(), 0x5a5a5a5a5a5a5a5aull);
    Keys expected = c.keys;
    for (size_t s = 0; s < n; s += kBlock)
      std::sort(expected.begin() + long(s), expected.begin() + long(std::min(n, s + kBlock)));
    ASSERT_EQ(Keys(buffer.begin() + 1, buffer.end() - 1), expected);
  }
}

TEST_P(BlockSortIsa, MergeBlocksFrontToBack) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    Keys keys = c.keys;
    blockSort(keys.data(), int(keys.size()), GetParam());
    Keys visited;
    mergeBlocks(keys.data(), int(keys.size()), [&](uint64_t k) { visited.push_back(k); });
    ASSERT_EQ(visited, stdSorted(c.keys));
  }
}

TEST_P(BlockSortIsa, MergeBlocksBackToFront) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.name);
    Keys keys = c.keys;
    blockSort(keys.data(), int(keys.size()), GetParam());
    Keys visited;
    mergeBlocksBackToFront(keys.data(), int(keys.size()),
                           [&](uint64_t k) { visited.push_back(k); });
    const Keys sorted = stdSorted(c.keys);
    ASSERT_EQ(visited, Keys(sorted.rbegin(), sorted.rend()));
  }
}

TEST_P(BlockSortIsa, BlockMergeSort) {
  expectSortsLikeStd(cases(),
                     [](uint64_t* k, int n, uint64_t* s) { blockMergeSort(k, n, s, GetParam()); });
}

// Two-way SIMD merges of runs with long stretches from one side, duplicates across the runs and
// lengths that leave partial 8-key chunks at every point.
TEST_P(BlockSortIsa, BlockMergeSortInterleavings) {
  std::mt19937_64 rng(17);
  for (int n : {33, 40, 47, 64, 65, 71, 96, 100, 130, 200, 333, 700}) {
    for (int pattern = 0; pattern < 4; ++pattern) {
      SCOPED_TRACE(std::to_string(n) + "/" + std::to_string(pattern));
      Keys keys(static_cast<size_t>(n));
      for (int i = 0; i < n; ++i) {
        const uint64_t r = rng() >> 1;
        switch (pattern) {
          case 0: keys[size_t(i)] = r % 4; break;                         // heavy duplicates
          case 1: keys[size_t(i)] = uint64_t(i % 37) << 20; break;        // runs of equal keys
          case 2: keys[size_t(i)] = (i / 32) % 2 ? r : r >> 40; break;    // whole blocks apart
          default: keys[size_t(i)] = uint64_t(n - i) * 3 + r % 5; break;  // nearly reversed
        }
      }
      Keys sorted = keys;
      Keys scratch(keys.size());
      blockMergeSort(sorted.data(), n, scratch.data(), GetParam());
      ASSERT_EQ(sorted, stdSorted(keys));
    }
  }
}

// Many lists packed back to back, each sorted in place, as a resolve might: every list must come
// out sorted and its neighbours untouched (partial blocks are stored without masked stores, and
// must not write past their list).
TEST_P(BlockSortIsa, PackedLists) {
  std::mt19937_64 rng(19);
  std::vector<int> sizes;
  for (int i = 0; i < 300; ++i) sizes.push_back(int(rng() % 80));
  Keys packed;
  for (int n : sizes) {
    const Keys list = randomKeys(n, rng);
    packed.insert(packed.end(), list.begin(), list.end());
  }
  Keys sorted = packed;
  Keys scratch(80);
  size_t at = 0;
  for (int n : sizes) {
    blockMergeSort(sorted.data() + at, n, scratch.data(), GetParam());
    std::sort(packed.begin() + long(at), packed.begin() + long(at) + n);
    at += size_t(n);
  }
  EXPECT_EQ(sorted, packed);
}

TEST_P(BlockSortIsa, RbsSort) {
  expectSortsLikeStd(cases(),
                     [](uint64_t* k, int n, uint64_t* s) { rbsSort(k, n, s, GetParam()); });
}

// The active path follows forceIsa, and the dispatching blockSort(keys, n) (with its inline
// scalar shortcut for tiny lists) sorts like the forced path.
TEST_P(BlockSortIsa, ForcedDispatch) {
  ASSERT_TRUE(forceIsa(GetParam()));
  EXPECT_EQ(activeIsa(), GetParam());
  expectSortsLikeStd(cases(), [](uint64_t* k, int n, uint64_t* s) { rbsSort(k, n, s); });
  expectSortsLikeStd(cases(), [](uint64_t* k, int n, uint64_t* s) { blockMergeSort(k, n, s); });
  resetIsa();
}

INSTANTIATE_TEST_SUITE_P(SortKernels, BlockSortIsa,
                         testing::Values(Isa::Scalar, Isa::Avx2, Isa::Avx512),
                         [](const testing::TestParamInfo<Isa>& param) {
                           return std::string(isaName(param.param));
                         });

TEST(SortKernels, IsaQueries) {
  EXPECT_TRUE(isaSupported(Isa::Scalar));
  EXPECT_TRUE(isaSupported(bestIsa()));
  EXPECT_TRUE(isaSupported(activeIsa()));
  if (!isaSupported(Isa::Avx512)) {
    const Isa before = activeIsa();
    EXPECT_FALSE(forceIsa(Isa::Avx512));
    EXPECT_EQ(activeIsa(), before);
  }
}

// The linear merge at explicit head counts, as BMA instantiates it per interval.
TEST(SortKernels, MergeBlocksLinearAtIntervalMaxima) {
  std::mt19937_64 rng(7);
  for (int n : {1, 31, 32, 33, 64, 65, 127, 128, 200, 256}) {
    SCOPED_TRACE(n);
    Keys keys = randomKeys(n, rng);
    const Keys sorted = stdSorted(keys);
    blockSort(keys.data(), n);
    Keys front;
    mergeBlocksLinear<8>(keys.data(), n, [&](uint64_t k) { front.push_back(k); });
    EXPECT_EQ(front, sorted);
    Keys back;
    mergeBlocksLinearBackToFront<8>(keys.data(), n, [&](uint64_t k) { back.push_back(k); });
    EXPECT_EQ(back, Keys(sorted.rbegin(), sorted.rend()));
  }
}

// A visitor returning false stops the merge (front-to-back compositing once opaque).
TEST(SortKernels, MergeBlocksStopsWhenVisitorDeclines) {
  std::mt19937_64 rng(11);
  for (int n : {20, 100, 1500}) {
    SCOPED_TRACE(n);
    Keys keys = randomKeys(n, rng);
    const Keys sorted = stdSorted(keys);
    blockSort(keys.data(), n);
    Keys visited;
    mergeBlocks(keys.data(), n, [&](uint64_t k) {
      visited.push_back(k);
      return visited.size() < 10;
    });
    EXPECT_EQ(visited, Keys(sorted.begin(), sorted.begin() + 10));
  }
}

// Beyond the stack heap's capacity (32768 keys) the merge still is exact.
TEST(SortKernels, MergeBlocksBeyondStackHeap) {
  std::mt19937_64 rng(13);
  const int n = kMaxStackHeapBlocks * kBlock + 1000;
  Keys keys = randomKeys(n, rng);
  for (int i = 0; i < n; i += 3) keys[size_t(i)] = keys[size_t(i / 2)];  // duplicates
  const Keys sorted = stdSorted(keys);
  Keys scratch(static_cast<size_t>(n));
  Keys front = keys;
  rbsSort(front.data(), n, scratch.data());
  EXPECT_EQ(front, sorted);
  Keys blocks = keys;
  blockSort(blocks.data(), n);
  Keys back;
  mergeBlocksBackToFront(blocks.data(), n, [&](uint64_t k) { back.push_back(k); });
  EXPECT_EQ(back, Keys(sorted.rbegin(), sorted.rend()));
}

}  // namespace
}  // namespace deepimage::sort
