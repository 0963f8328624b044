// The resolve driver: BASE runs one kernel over every pixel in raster order with a buffer
// sized to MAX_FRAGS; BMA first groups pixels by depth-complexity interval (the CPU's stencil
// mask) and runs each interval through a kernel specialised for its maximum. Both can try a
// PRESORT template before sorting, and both cap lists at MAX_FRAGS keeping the nearest.
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <memory>
#include <optional>

#include "deepimage/Error.h"
#include "deepimage/Technique.h"
#include "resolve/CompositeBatch.h"
#include "resolve/InPlaceRbs.h"
#include "resolve/PixelKernels.h"
#include "resolve/Presort.h"
#include "util/Timing.h"

namespace deepimage {
namespace {

using resolve::CompositeSpec;
using util::Clock;
using util::msSince;

// Per-thread buffers: the "local memory" of a CPU thread.
struct ThreadBuffers {
  std::vector<uint64_t> keys;
  std::vector<uint64_t> scratch;
  std::vector<uint64_t> overflow;  // a list longer than MAX_FRAGS, before truncation
  // Cursors of the in-place merge on non-contiguous layouts (RBS-G).
  std::vector<uint32_t> nodeCursors;
  std::vector<resolve::LinkedPagesWalker::Pos> pageCursors;
  std::vector<uint64_t> slotCursors;
  std::vector<uint32_t> blockLeft;
  std::vector<uint64_t> blockHeads;
  uint64_t droppedPixels = 0;
  uint64_t droppedFragments = 0;
  uint64_t presorted = 0;
  uint64_t sorted = 0;
};

struct Context {
  Lfb& lfb;
  const ResolveOptions& options;
  CompositeSpec composite;
  uint32_t maxFrags;  // cap on a list; UINT32_MAX when none
  const resolve::PresortTemplates* presort;
  tbb::enumerable_thread_specific<ThreadBuffers>& buffers;
  Image& out;
  // Set for the layouts whose lists RBS-G walks in place rather than addresses contiguously.
  lfb::LinkedListLfb* linkedLists = nullptr;
  lfb::LinkedPagesLfb* linkedPages = nullptr;
  lfb::CoalescedLfb* coalesced = nullptr;
};

// RBS-G where the lists are not contiguous: sort and merge them where they lie.
glm::vec4 resolveInPlace(const Context& ctx, size_t pixel, uint32_t n, ThreadBuffers& tb) {
  if (ctx.linkedLists)
    return resolve::inPlaceRbs(resolve::LinkedListWalker{*ctx.linkedLists, pixel}, n, ctx.composite,
                               tb.nodeCursors, tb.blockLeft, tb.blockHeads);
  if (ctx.linkedPages)
    return resolve::inPlaceRbs(resolve::LinkedPagesWalker{*ctx.linkedPages, pixel}, n,
                               ctx.composite, tb.pageCursors, tb.blockLeft, tb.blockHeads);
  return resolve::inPlaceRbs(resolve::CoalescedWalker{*ctx.coalesced, pixel}, n, ctx.composite,
                             tb.slotCursors, tb.blockLeft, tb.blockHeads);
}

// Loads a pixel's keys into buf (capacity >= min(count, maxFrags)), truncating to the nearest
// maxFrags. Returns the number of keys to resolve.
uint32_t loadPixel(const Context& ctx, size_t pixel, uint32_t count, uint64_t* buf,
                   ThreadBuffers& tb) {
  if (count <= ctx.maxFrags) {
    ctx.lfb.loadKeys(pixel, buf, count);
    return count;
  }
  tb.overflow.resize(count);
  ctx.lfb.loadKeys(pixel, tb.overflow.data(), count);
  // Keep the nearest, never the last drawn.
  std::nth_element(tb.overflow.begin(), tb.overflow.begin() + ctx.maxFrags, tb.overflow.end());
  std::copy(tb.overflow.begin(), tb.overflow.begin() + ctx.maxFrags, buf);
  ++tb.droppedPixels;
  tb.droppedFragments += count - ctx.maxFrags;
  return ctx.maxFrags;
}

// Keeps the nearest maxFrags of a list sorted in place; returns how many are kept.
uint32_t truncateInPlace(const Context& ctx, uint64_t* keys, uint32_t n, ThreadBuffers& tb) {
  if (n <= ctx.maxFrags) return n;
  std::nth_element(keys, keys + ctx.maxFrags, keys + n);
  ++tb.droppedPixels;
  tb.droppedFragments += n - ctx.maxFrags;
  return ctx.maxFrags;
}

template <SortKind kSort, uint32_t kMax>
void resolvePixel(const Context& ctx, size_t pixel, uint32_t count, uint64_t* buf,
                  ThreadBuffers& tb) {
  if (count == 0) {
    ctx.out.pixels[pixel] = ctx.composite.background;
    return;
  }
  uint64_t* keys = buf;
  uint32_t n;
  if constexpr (kSort == SortKind::RegisterBlockGlobal) {
    // In place in LFB memory: truncation, block sort and merge all work there.
    keys = ctx.lfb.keysInPlace(pixel);
    if (!keys) {
      // Linked and strided lists: walked in place, unless a template must read them first or
      // MAX_FRAGS must pick the nearest, which need the list in a local buffer.
      ++tb.sorted;
      if (!ctx.presort && count <= ctx.maxFrags) {
        ctx.out.pixels[pixel] = resolveInPlace(ctx, pixel, count, tb);
        return;
      }
      n = loadPixel(ctx, pixel, count, buf, tb);
      if (ctx.presort && ctx.presort->apply(pixel, buf, n, tb.scratch.data())) {
        ++tb.presorted;
        ctx.out.pixels[pixel] = resolve::compositeSorted(tb.scratch.data(), n, ctx.composite);
      } else if (count <= ctx.maxFrags) {
        ctx.out.pixels[pixel] = resolveInPlace(ctx, pixel, count, tb);
      } else {
        ctx.out.pixels[pixel] = resolve::sortAndComposite<SortKind::RegisterBlockLocal, kMax>(
            buf, n, tb.scratch.data(), ctx.composite);
      }
      return;
    }
    n = truncateInPlace(ctx, keys, count, tb);
  } else {
    n = loadPixel(ctx, pixel, count, buf, tb);
  }
  ++tb.sorted;
  if (ctx.presort && ctx.presort->apply(pixel, keys, n, tb.scratch.data())) {
    ++tb.presorted;
    ctx.out.pixels[pixel] = resolve::compositeSorted(tb.scratch.data(), n, ctx.composite);
    return;
  }
  ctx.out.pixels[pixel] =
      resolve::sortAndComposite<kSort, kMax>(keys, n, tb.scratch.data(), ctx.composite);
}

void ensure(std::vector<uint64_t>& v, size_t n) {
  if (v.size() < n) v.resize(n);
}

// BASE: every pixel through one kernel with a MAX_FRAGS-sized local array.
template <SortKind kSort>
void resolveBase(const Context& ctx, uint32_t arraySize, const std::vector<uint32_t>& counts) {
  const size_t pixels = ctx.lfb.pixelCount();
  // RBS-G blending `over`: each list is sorted where it lies, and sixteen at a time are blended
  // side by side (CompositeBatch.h) instead of each as soon as it is sorted. Lists the kernel
  // blends as it merges, and layouts whose lists are not contiguous, take resolvePixel.
  const bool batched = kSort == SortKind::RegisterBlockGlobal && !ctx.presort &&
                       ctx.composite.op == CompositeOperator::Over;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pixels, 2048), [&](auto range) {
    ThreadBuffers& tb = ctx.buffers.local();
    ensure(tb.keys, arraySize);
    ensure(tb.scratch, arraySize);
    if (!batched) {
      for (size_t p = range.begin(); p != range.end(); ++p)
        resolvePixel<kSort, 0>(ctx, p, counts[p], tb.keys.data(), tb);
      return;
    }
    resolve::CompositeBatch batch(ctx.composite.background);
    for (size_t p = range.begin(); p != range.end(); ++p) {
      uint64_t* keys = counts[p] ? ctx.lfb.keysInPlace(p) : nullptr;
      if (!keys) {
        resolvePixel<kSort, 0>(ctx, p, counts[p], tb.keys.data(), tb);
        continue;
      }
      const uint32_t n = truncateInPlace(ctx, keys, counts[p], tb);
      ++tb.sorted;
      glm::vec4 merged;
      if (resolve::sortForComposite<kSort, 0>(keys, n, tb.scratch.data(), ctx.composite, merged))
        batch.add(keys, n, &ctx.out.pixels[p]);
      else
        ctx.out.pixels[p] = merged;
    }
  });
}

// One BMA interval with its maximum known at compile time: the array lives on the stack.
template <SortKind kSort, uint32_t kMax>
void resolveInterval(const Context& ctx, const uint32_t* pixels, size_t n,
                     const std::vector<uint32_t>& counts, ThreadBuffers& tb) {
  ensure(tb.scratch, std::min(kMax, ctx.maxFrags));
  alignas(64) uint64_t local[kMax <= 1024 ? kMax : 1];
  uint64_t* buf = local;
  if constexpr (kMax > 1024) {
    ensure(tb.keys, kMax);
    buf = tb.keys.data();
  }
  for (size_t i = 0; i < n; ++i)
    resolvePixel<kSort, kMax>(ctx, pixels[i], counts[pixels[i]], buf, tb);
}

template <SortKind kSort, uint32_t kMax = 8>
void dispatchInterval(uint32_t interval, const Context& ctx, const uint32_t* pixels, size_t n,
                      const std::vector<uint32_t>& counts, ThreadBuffers& tb) {
  if constexpr (kMax < 4096) {
    if (bmaIntervalMax(interval) > kMax)
      return dispatchInterval<kSort, kMax * 2>(interval, ctx, pixels, n, counts, tb);
    resolveInterval<kSort, kMax>(ctx, pixels, n, counts, tb);
  } else {
    // Past 4096 no specialisation pays: the deepest lists share one dynamic kernel.
    for (size_t i = 0; i < n; ++i) {
      const uint32_t p = pixels[i];
      const uint32_t c = std::min(counts[p], ctx.maxFrags);
      ensure(tb.keys, c);
      ensure(tb.scratch, c);
      resolvePixel<kSort, 0>(ctx, p, counts[p], tb.keys.data(), tb);
    }
  }
}

// Pixels per BMA group. The GPU groups the whole screen by interval with the stencil buffer
// and still reads each pass in screen order; a CPU thread groups a run of pixels at a time, so
// that every interval's kernel reads LFB memory and writes the image close to where the
// previous one did (grouping the whole screen first measured 10-40% slower: scattered reads).
constexpr size_t kBmaGroupPixels = 4096;
constexpr uint32_t kIntervals = 32;  // 8 << 31 is beyond any 32-bit count

struct GroupState {
  std::vector<uint32_t> grouped;
  std::vector<uint64_t> intervalPixels;
  double groupMs = 0.0;
};

template <SortKind kSort>
void resolveBma(const Context& ctx, ResolveStats& stats, const std::vector<uint32_t>& counts) {
  const auto t = Clock::now();
  const size_t pixels = counts.size();
  tbb::enumerable_thread_specific<GroupState> groups;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, pixels, kBmaGroupPixels), [&](auto range) {
    GroupState& g = groups.local();
    if (g.intervalPixels.empty()) g.intervalPixels.assign(kIntervals, 0);
    ThreadBuffers& tb = ctx.buffers.local();
    const auto groupStart = Clock::now();
    // A counting sort of this run's pixels by interval, raster order kept within each; empty
    // pixels show the background (the thesis's stencil skips them entirely).
    uint32_t starts[kIntervals + 1] = {};
    for (size_t p = range.begin(); p != range.end(); ++p) {
      if (counts[p])
        ++starts[bmaInterval(std::min(counts[p], ctx.maxFrags)) + 1];
      else
        ctx.out.pixels[p] = ctx.composite.background;
    }
    for (uint32_t i = 0; i < kIntervals; ++i) starts[i + 1] += starts[i];
    g.grouped.resize(starts[kIntervals]);
    uint32_t cursor[kIntervals];
    std::copy(starts, starts + kIntervals, cursor);
    for (size_t p = range.begin(); p != range.end(); ++p)
      if (counts[p])
        g.grouped[cursor[bmaInterval(std::min(counts[p], ctx.maxFrags))]++] = uint32_t(p);
    g.groupMs += msSince(groupStart);
    for (uint32_t i = 0; i < kIntervals; ++i) {
      const uint32_t n = starts[i + 1] - starts[i];
      if (!n) continue;
      g.intervalPixels[i] += n;
      dispatchInterval<kSort>(i, ctx, g.grouped.data() + starts[i], n, counts, tb);
    }
  });
  // Grouping ran inside the threads: report its share of the wall time.
  double groupMs = 0.0;
  size_t threads = 0;
  stats.intervalPixels.assign(kIntervals, 0);
  for (const GroupState& g : groups) {
    groupMs += g.groupMs;
    ++threads;
    for (uint32_t i = 0; i < g.intervalPixels.size(); ++i)
      stats.intervalPixels[i] += g.intervalPixels[i];
  }
  while (!stats.intervalPixels.empty() && stats.intervalPixels.back() == 0)
    stats.intervalPixels.pop_back();
  const double totalMs = msSince(t);
  const double groupShare = threads ? groupMs / double(threads) : 0.0;
  stats.stages.push_back({"group by interval", groupShare});
  stats.stages.push_back({"sort + composite", totalMs - groupShare});
}

template <SortKind kSort>
void run(const Context& ctx, ResolveStats& stats, bool bma, uint32_t peak,
         const std::vector<uint32_t>& counts) {
  if (bma) return resolveBma<kSort>(ctx, stats, counts);
  const auto t = Clock::now();
  resolveBase<kSort>(ctx, std::min(peak, ctx.maxFrags), counts);
  stats.stages.push_back({"sort + composite", msSince(t)});
}

}  // namespace

Image resolveLfb(Lfb& lfb, glm::vec4 background, const ResolveOptions& options,
                 ResolveStats* statsOut) {
  Image out;
  resolveLfb(lfb, background, options, out, statsOut);
  return out;
}

void resolveLfb(Lfb& lfb, glm::vec4 background, const ResolveOptions& options, Image& out,
                ResolveStats* statsOut) {
  const Technique& tech = options.technique;
  if (options.earlyExitVisibility > 0.0f && options.op == CompositeOperator::Over)
    throw Error("early exit needs front-to-back compositing (under); over runs back to front");
  if (options.earlyExitVisibility < 0.0f || options.earlyExitVisibility >= 1.0f)
    throw Error("early-exit visibility must be in [0, 1)");

  ResolveStats stats;
  if (out.width != lfb.width() || out.height != lfb.height())
    out = Image(lfb.width(), lfb.height());
  const int threads =
      options.threads > 0 ? options.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  arena.execute([&] {
    // Per-pixel counts: BMA groups by them and BASE sizes its array from their peak (the
    // thesis fixes MAX_FRAGS ahead; here it is measured, and timed, every frame).
    auto t = Clock::now();
    std::vector<uint32_t> counts(lfb.pixelCount());
    tbb::parallel_for(tbb::blocked_range<size_t>(0, counts.size(), 4096), [&](auto r) {
      for (size_t p = r.begin(); p != r.end(); ++p) counts[p] = lfb.count(p);
    });
    uint32_t peak = 0;
    for (uint32_t c : counts) peak = std::max(peak, c);
    stats.stages.push_back({"count fragments", msSince(t)});
    stats.peak = peak;
    const uint32_t cap = options.maxFrags ? options.maxFrags : UINT32_MAX;
    stats.maxFrags = options.maxFrags ? options.maxFrags : std::max(1u, std::bit_ceil(peak));

    std::optional<resolve::PresortTemplates> presort;
    if (tech.presort) {
      t = Clock::now();
      presort.emplace(lfb, std::min(peak, cap));
      stats.stages.push_back({"presort templates", msSince(t)});
    }
    tbb::enumerable_thread_specific<ThreadBuffers> buffers;
    const Context ctx{lfb,
                      options,
                      {background, options.op, options.earlyExitVisibility},
                      cap,
                      presort ? &*presort : nullptr,
                      buffers,
                      out,
                      dynamic_cast<lfb::LinkedListLfb*>(&lfb),
                      dynamic_cast<lfb::LinkedPagesLfb*>(&lfb),
                      dynamic_cast<lfb::CoalescedLfb*>(&lfb)};
    const bool bma = tech.allocation == Allocation::Bma;
    switch (tech.sort) {
      case SortKind::Insertion: run<SortKind::Insertion>(ctx, stats, bma, peak, counts); break;
      case SortKind::InsertionMerge:
        run<SortKind::InsertionMerge>(ctx, stats, bma, peak, counts);
        break;
      case SortKind::RegisterBlockLocal:
        run<SortKind::RegisterBlockLocal>(ctx, stats, bma, peak, counts);
        break;
      case SortKind::RegisterBlockGlobal:
        run<SortKind::RegisterBlockGlobal>(ctx, stats, false, peak, counts);
        break;
      case SortKind::Std: run<SortKind::Std>(ctx, stats, false, peak, counts); break;
      case SortKind::Vq: run<SortKind::Vq>(ctx, stats, false, peak, counts); break;
    }
    for (const ThreadBuffers& tb : buffers) {
      stats.droppedPixels += tb.droppedPixels;
      stats.droppedFragments += tb.droppedFragments;
      stats.presortedPixels += tb.presorted;
      stats.sortedPixels += tb.sorted;
    }
  });
  if (statsOut) *statsOut = std::move(stats);
}

}  // namespace deepimage
