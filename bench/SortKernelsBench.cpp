// Micro-benchmarks of the per-pixel sort kernels (src/sort): the chapter 4 candidates, RS
// (listing 5.5) and RBS (section 5.3, listings 5.5-5.6), over the list sizes and orders a resolve
// meets. The resolve sorts millions of short independent lists, so each iteration sorts about
// kKeysPerIteration keys as many lists of n, copied fresh from a pristine pool (the "copy"
// benchmark measures the copy alone), and the rate reported is keys sorted per second.
//
// The pool holds kPoolKeys keys and successive iterations take successive slices of it. Repeating
// one small set instead lets the branch predictor memorise its outcomes (a resolve never sees the
// same pixel twice): with 8192 repeated keys, branchy kernels such as insertion sort, std::sort
// and a branchy merge measured 2-5x faster than on fresh data.
//
// Names are kernel/order/n, e.g. "rbs-avx512/random/128"; filter with --benchmark_filter.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "sort/SortKernels.h"

namespace {

using namespace deepimage::sort;
using Keys = std::vector<uint64_t>;

constexpr int kKeysPerIteration = 4096;
constexpr int kPoolKeys = 1 << 18;  // 2 MiB: beyond what a branch predictor can learn

enum class Order { Random, Sorted, Reverse, FewDistinct };
constexpr Order kOrders[] = {Order::Random, Order::Sorted, Order::Reverse, Order::FewDistinct};

const char* orderName(Order order) {
  switch (order) {
    case Order::Sorted: return "sorted";
    case Order::Reverse: return "reverse";
    case Order::FewDistinct: return "few";
    default: return "random";
  }
}

// Fragment-like keys (positive float depth in the high half, colour in the low half).
uint64_t key(float depth, uint32_t rgba) {
  return (uint64_t(std::bit_cast<uint32_t>(depth)) << 32) | rgba;
}

// `count` lists of n keys each, back to back.
Keys makeLists(int n, int count, Order order) {
  std::mt19937_64 rng(uint64_t(n) * 4 + uint64_t(order));
  std::uniform_real_distribution<float> depth(0.1f, 100.0f);
  Keys keys(size_t(n) * size_t(count));
  for (uint64_t& k : keys)
    k = order == Order::FewDistinct ? key(float(1 + rng() % 4), 0xff808080u)
                                    : key(depth(rng), uint32_t(rng()));
  for (int l = 0; l < count; ++l) {
    const auto first = keys.begin() + long(l) * n;
    if (order == Order::Sorted) std::sort(first, first + n);
    if (order == Order::Reverse) std::sort(first, first + n, std::greater<>());
  }
  return keys;
}

// The pool for (n, order), blockSort-ed per list if asked. Benchmarks run in registration order,
// grouped by (n, order), so caching the latest pool of each kind avoids regenerating it.
const Keys& pool(int n, Order order, bool blockSorted) {
  struct Cached {
    int n = -1;
    Order order = Order::Random;
    Keys keys;
  };
  static Cached cache[2];
  Cached& c = cache[blockSorted ? 1 : 0];
  if (c.n != n || c.order != order) {
    c.n = n;
    c.order = order;
    c.keys = makeLists(n, std::max(1, kPoolKeys / n), order);
    if (blockSorted)
      for (size_t s = 0; s + size_t(n) <= c.keys.size(); s += size_t(n)) blockSort(&c.keys[s], n);
  }
  return c.keys;
}

// SortOne(keys, n, scratch) sorts one list in place.
template <class SortOne>
void benchSort(benchmark::State& state, int n, Order order, SortOne sortOne) {
  const Keys& pristine = pool(n, order, false);
  const int count = std::max(1, kKeysPerIteration / n);
  const size_t sliceKeys = size_t(count) * size_t(n);
  const size_t slices = pristine.size() / sliceKeys;
  Keys work(sliceKeys);
  Keys scratch(static_cast<size_t>(n));
  size_t slice = 0;
  for (auto _ : state) {
    std::memcpy(work.data(), &pristine[slice * sliceKeys], sizeof(uint64_t) * sliceKeys);
    slice = slice + 1 == slices ? 0 : slice + 1;
    for (int l = 0; l < count; ++l) sortOne(work.data() + size_t(l) * size_t(n), n, scratch.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * int64_t(count) * n);
}

// The merge alone, over lists already blockSort-ed (read-only, so no copy).
template <bool kFrontToBack>
void benchMerge(benchmark::State& state, int n, Order order) {
  const Keys& lists = pool(n, order, true);
  const int count = std::max(1, kKeysPerIteration / n);
  const size_t sliceKeys = size_t(count) * size_t(n);
  const size_t slices = lists.size() / sliceKeys;
  size_t slice = 0;
  for (auto _ : state) {
    uint64_t sum = 0;
    const auto visit = [&sum](uint64_t k) { sum += k; };
    for (int l = 0; l < count; ++l) {
      const uint64_t* keys = &lists[slice * sliceKeys + size_t(l) * size_t(n)];
      if constexpr (kFrontToBack)
        mergeBlocks(keys, n, visit);
      else
        mergeBlocksBackToFront(keys, n, visit);
    }
    slice = slice + 1 == slices ? 0 : slice + 1;
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * int64_t(count) * n);
}

// registerSort at the smallest interval maximum BMA would use for n.
void registerSortSized(uint64_t* keys, int n) {
  if (n <= 4)
    registerSort<4>(keys, n);
  else if (n <= 8)
    registerSort<8>(keys, n);
  else if (n <= 16)
    registerSort<16>(keys, n);
  else
    registerSort<32>(keys, n);
}

// RBS as the resolve uses it: block sort, then the merge consumed by a visitor.
void rbsVisit(uint64_t* keys, int n, Isa isa, uint64_t& sum) {
  blockSort(keys, n, isa);
  mergeBlocks(keys, n, [&sum](uint64_t k) { sum += k; });
}

template <class Fn>
void add(const std::string& kernel, Order order, int n, Fn fn) {
  const std::string name = kernel + "/" + orderName(order) + "/" + std::to_string(n);
  benchmark::RegisterBenchmark(name.c_str(),
                               [=](benchmark::State& state) { benchSort(state, n, order, fn); });
}

void registerAll() {
  const int sizes[] = {1,  2,  3,  4,   5,   7,   8,   13,  16,   24,
                       32, 33, 64, 100, 128, 256, 300, 512, 1000, 1024};
  std::vector<Isa> isas;
  for (Isa isa : {Isa::Scalar, Isa::Avx2, Isa::Avx512})
    if (isaSupported(isa)) isas.push_back(isa);
  for (Order order : kOrders) {
    for (int n : sizes) {
      add("copy", order, n, [](uint64_t*, int, uint64_t*) {});
      add("std::sort", order, n, [](uint64_t* k, int m, uint64_t*) { std::sort(k, k + m); });
      add("vqsort", order, n, [](uint64_t* k, int m, uint64_t*) { vqSort(k, m); });
      add("insertion", order, n, [](uint64_t* k, int m, uint64_t*) { insertionSort(k, m); });
      add("merge", order, n, [](uint64_t* k, int m, uint64_t* s) { mergeSort(k, m, s); });
      add("shell", order, n, [](uint64_t* k, int m, uint64_t*) { shellSort(k, m); });
      add("heap", order, n, [](uint64_t* k, int m, uint64_t*) { heapSort(k, m); });
      add("ims", order, n, [](uint64_t* k, int m, uint64_t* s) { insertionMergeSort(k, m, s); });
      if (n <= kBlock) {
        add("registerSort", order, n,
            [](uint64_t* k, int m, uint64_t*) { registerSortSized(k, m); });
        add("registerSort32", order, n,
            [](uint64_t* k, int m, uint64_t*) { registerSort<32>(k, m); });
      }
      // blockSort alone (a full sort only for n <= kBlock), with each path's own tiny network,
      // and the dispatching entry with its inline scalar shortcut.
      for (Isa isa : isas)
        add(std::string("blockSort-") + isaName(isa), order, n,
            [isa](uint64_t* k, int m, uint64_t*) { blockSort(k, m, isa); });
      add("blockSort", order, n, [](uint64_t* k, int m, uint64_t*) { blockSort(k, m); });
      for (Isa isa : isas)
        add(std::string("blockMergeSort-") + isaName(isa), order, n,
            [isa](uint64_t* k, int m, uint64_t* s) { blockMergeSort(k, m, s, isa); });
      add("blockMergeSort", order, n,
          [](uint64_t* k, int m, uint64_t* s) { blockMergeSort(k, m, s); });
      for (Isa isa : isas) {
        add(std::string("rbs-") + isaName(isa), order, n, [isa](uint64_t* k, int m, uint64_t*) {
          uint64_t sum = 0;
          rbsVisit(k, m, isa, sum);
          benchmark::DoNotOptimize(sum);
        });
      }
      const std::string at = std::string("/") + orderName(order) + "/" + std::to_string(n);
      benchmark::RegisterBenchmark(("mergeBlocks" + at).c_str(), [=](benchmark::State& state) {
        benchMerge<true>(state, n, order);
      });
      benchmark::RegisterBenchmark(
          ("mergeBlocksBackToFront" + at).c_str(),
          [=](benchmark::State& state) { benchMerge<false>(state, n, order); });
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  registerAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::AddCustomContext("sort_isa_active", isaName(activeIsa()));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
