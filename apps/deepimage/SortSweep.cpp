#include "SortSweep.h"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <functional>
#include <random>

#include "sort/SortKernels.h"
#include "util/Statistics.h"

namespace deepimage::cli {
namespace {

// Lists come fresh from a pool larger than a branch predictor can learn (see
// bench/SortKernelsBench.cpp: repeating a small set made branchy sorts look 2-5x faster).
constexpr size_t kPoolKeys = size_t(1) << 20;
constexpr size_t kKeysPerMeasure = size_t(1) << 19;

using Kernel = std::function<void(uint64_t*, int, uint64_t*)>;

volatile uint64_t gSink = 0;

// Nanoseconds to copy and sort kKeysPerMeasure keys as lists of n, from successive slices.
double timeLists(const std::vector<uint64_t>& pool, int n, const Kernel& kernel,
                 std::vector<uint64_t>& work, std::vector<uint64_t>& scratch) {
  const size_t lists = std::max<size_t>(1, kKeysPerMeasure / size_t(n));
  const auto t = std::chrono::steady_clock::now();
  size_t at = 0;
  uint64_t sink = 0;
  for (size_t l = 0; l < lists; ++l) {
    if (at + size_t(n) > pool.size()) at = 0;
    std::memcpy(work.data(), pool.data() + at, size_t(n) * sizeof(uint64_t));
    at += size_t(n);
    kernel(work.data(), n, scratch.data());
    sink += work[size_t(n) / 2];
  }
  const double ns =
      std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t).count();
  // A volatile store of a sorted key keeps the sorts from being optimised away.
  gSink = sink;
  return ns / double(lists);
}

}  // namespace

std::vector<SortSweepPoint> measureSortKernels(int repeat) {
  std::mt19937_64 rng(12345);
  std::vector<uint64_t> pool(kPoolKeys);
  for (uint64_t& k : pool) k = rng();
  std::vector<uint64_t> work(1024), scratch(1024);

  const std::vector<std::pair<std::string, Kernel>> kernels = {
      {"insertion", [](uint64_t* k, int n, uint64_t*) { sort::insertionSort(k, n); }},
      {"shell", [](uint64_t* k, int n, uint64_t*) { sort::shellSort(k, n); }},
      {"heap", [](uint64_t* k, int n, uint64_t*) { sort::heapSort(k, n); }},
      {"merge", [](uint64_t* k, int n, uint64_t* s) { sort::mergeSort(k, n, s); }},
      {"IMS", [](uint64_t* k, int n, uint64_t* s) { sort::insertionMergeSort(k, n, s); }},
      {"RBS", [](uint64_t* k, int n, uint64_t* s) { sort::blockMergeSort(k, n, s); }},
      {"std::sort", [](uint64_t* k, int n, uint64_t*) { std::sort(k, k + n); }},
      {"vqsort (Highway)", [](uint64_t* k, int n, uint64_t*) { sort::vqSort(k, n); }},
  };
  const Kernel copyOnly = [](uint64_t*, int, uint64_t*) {};
  std::vector<SortSweepPoint> points;
  for (int n : {1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024}) {
    std::vector<double> copies;
    for (int r = 0; r < repeat; ++r) copies.push_back(timeLists(pool, n, copyOnly, work, scratch));
    const double copy = util::upperMedian(copies);
    for (const auto& [name, kernel] : kernels) {
      std::vector<double> times;
      timeLists(pool, n, kernel, work, scratch);  // warm-up
      for (int r = 0; r < repeat; ++r) times.push_back(timeLists(pool, n, kernel, work, scratch));
      points.push_back({name, n, std::max(0.0, util::upperMedian(times) - copy)});
    }
  }
  return points;
}

}  // namespace deepimage::cli
