// The resolve (thesis chapters 4 and 5): resolvePixel(pixel) loads a pixel's list, sorts it and
// composites. Two entry points include it: resolve.frag (a full-screen triangle, BMA under the
// stencil test, as in the thesis) and resolve.comp (a compute dispatch, BMA over lists of pixels
// binned by interval). SORT picks the kernel: insertion (IS), insertion or merge above 32
// (IMS), register block sort with a k-way merge that composites as it pops, with the blocks in
// a local array (RBS-L) or where they lie in LFB memory (RBS-G). MAX_FRAGS sizes the local
// array: BASE uses the next power of two at or above the peak, BMA one program per interval
// with its maximum.
#include "lfb.glsl"
#include "composite.glsl"

#if SORT == SORT_RBS_G
#ifndef LFB_ADDRESSABLE
#error RBS-G sorts in place and needs a layout with addressable lists
#endif
uint gPixel;
#define RS_LOAD(i) lfbData[lfbAddress(gPixel, i)]
#define RS_STORE(i, v) lfbData[lfbAddress(gPixel, i)] = v
#else
uvec2 gFrags[MAX_FRAGS];
#define RS_LOAD(i) gFrags[i]
#define RS_STORE(i, v) gFrags[i] = v
#endif

void insertionSort(uint lo, uint hi) {
  for (uint i = lo + 1u; i < hi; ++i) {
    uvec2 k = RS_LOAD(i);
    uint j = i;
    while (j > lo) {
      uvec2 prev = RS_LOAD(j - 1u);
      if (!keyLess(k, prev)) break;
      RS_STORE(j, prev);
      --j;
    }
    RS_STORE(j, k);
  }
}

#if SORT != SORT_RBS_G
// Loads the pixel's list into gFrags. Past MAX_FRAGS it keeps the nearest, never the last
// drawn, and leaves them sorted (returns true).
bool loadFragments(uint pixel, out uint n) {
  LfbIter it = lfbBegin(pixel);
  n = 0u;
  for (; lfbValid(it) && n < uint(MAX_FRAGS); lfbNext(it)) gFrags[n++] = lfbLoad(it);
  if (!lfbValid(it)) return false;
  insertionSort(0u, n);
  for (; lfbValid(it); lfbNext(it)) {
    uvec2 k = lfbLoad(it);
    if (!keyLess(k, gFrags[n - 1u])) continue;
    // Drop the farthest, insert k in order. (Loops test the index before reading the array:
    // an && in a for condition miscompiled on Mesa 22.3 llvmpipe.)
    uint j = n - 1u;
    while (j > 0u) {
      uvec2 prev = gFrags[j - 1u];
      if (!keyLess(k, prev)) break;
      gFrags[j] = prev;
      --j;
    }
    gFrags[j] = k;
  }
  return true;
}
#endif

vec4 compositeSorted(uint n) {
  Compositor s = compositorBegin();
#if COMPOSITE == COMPOSITE_OVER
  for (uint i = n; i-- > 0u;) compositorAdd(s, RS_LOAD(i).x);
#else
  for (uint i = 0u; i < n; ++i) {
    compositorAdd(s, RS_LOAD(i).x);
    if (compositorDone(s)) break;
  }
#endif
  return compositorFinish(s);
}

#if SORT == SORT_IMS && MAX_FRAGS > 32
// Runs of 32 by insertion, then bottom-up merges between gFrags and a scratch array.
uvec2 gScratch[MAX_FRAGS];
#define MERGE_PASS(SRC, DST)                                              \
  for (uint lo = 0u; lo < n; lo += 2u * w) {                              \
    uint mid = min(lo + w, n), hi = min(lo + 2u * w, n), a = lo, b = mid; \
    for (uint o = lo; o < hi; ++o) {                                      \
      if (b >= hi || (a < mid && !keyLess(SRC[b], SRC[a])))               \
        DST[o] = SRC[a++];                                                \
      else                                                                \
        DST[o] = SRC[b++];                                                \
    }                                                                     \
  }
void mergeSort(uint n) {
  for (uint lo = 0u; lo < n; lo += 32u) insertionSort(lo, min(lo + 32u, n));
  bool inScratch = false;
  for (uint w = 32u; w < n; w *= 2u) {
    if (inScratch) {
      MERGE_PASS(gScratch, gFrags)
    } else {
      MERGE_PASS(gFrags, gScratch)
    }
    inScratch = !inScratch;
  }
  if (inScratch)
    for (uint i = 0u; i < n; ++i) gFrags[i] = gScratch[i];
}
#endif

#if SORT == SORT_RBS_L || SORT == SORT_RBS_G
// rsSortBlock(base, n): the unrolled register insertion network (listing 5.5), generated in
// C++ for RS_BLOCK registers.
#include "register_sort.glsl"

#define RS_HEADS ((MAX_FRAGS + 31) / 32)
// Listing 5.6: sorted blocks of 32 merged by a k-way search over the block heads, compositing
// each fragment as it pops (back to front for over, front to back for under).
vec4 mergeComposite(uint n) {
  uint blocks = (n + 31u) / 32u;
  uint heads[RS_HEADS];
  for (uint b = 0u; b < blocks; ++b)
#if COMPOSITE == COMPOSITE_OVER
    heads[b] = min(32u * (b + 1u), n);
#else
    heads[b] = 32u * b;
#endif
  Compositor s = compositorBegin();
  for (uint k = 0u; k < n; ++k) {
    uint best = LFB_NULL;
    uvec2 bestKey = uvec2(0u);
    for (uint b = 0u; b < blocks; ++b) {
#if COMPOSITE == COMPOSITE_OVER
      if (heads[b] == 32u * b) continue;
      uvec2 key = RS_LOAD(heads[b] - 1u);
      if (best == LFB_NULL || keyLess(bestKey, key)) {
#else
      if (heads[b] == min(32u * (b + 1u), n)) continue;
      uvec2 key = RS_LOAD(heads[b]);
      if (best == LFB_NULL || keyLess(key, bestKey)) {
#endif
        best = b;
        bestKey = key;
      }
    }
    compositorAdd(s, bestKey.x);
#if COMPOSITE == COMPOSITE_OVER
    --heads[best];
#else
    if (compositorDone(s)) break;
    ++heads[best];
#endif
  }
  return compositorFinish(s);
}
#endif


#if PRESORT
// PRESORT: apply the tile's template and check it, abandoning at the first inversion; only
// pixels whose count matches the template's and whose order holds skip the sort.
layout(std430, binding = BINDING_PRESORT_OFFSETS) readonly buffer PresortOffsets { uint presortOffsets[]; };
layout(std430, binding = BINDING_PRESORT_PERM) readonly buffer PresortPerm { uint presortPerm[]; };
layout(std430, binding = BINDING_PRESORT_STATS) buffer PresortStats { uint presortedPixels; };
uniform uvec2 uTiles;

bool templateFits(uint pixel, uint n, out uint begin) {
  uint x = pixel % uLfbSize.x, y = pixel / uLfbSize.x;
  uint tile = (y / 16u) * uTiles.x + x / 16u;
  begin = presortOffsets[tile];
  if (presortOffsets[tile + 1u] - begin != n || n < 2u) return false;
  uvec2 previous = RS_LOAD(presortPerm[begin]);
  for (uint i = 1u; i < n; ++i) {
    uvec2 k = RS_LOAD(presortPerm[begin + i]);
    if (keyLess(k, previous)) return false;
    previous = k;
  }
  return true;
}

vec4 compositeTemplate(uint begin, uint n) {
  Compositor s = compositorBegin();
#if COMPOSITE == COMPOSITE_OVER
  for (uint i = n; i-- > 0u;) compositorAdd(s, RS_LOAD(presortPerm[begin + i]).x);
#else
  for (uint i = 0u; i < n; ++i) {
    compositorAdd(s, RS_LOAD(presortPerm[begin + i]).x);
    if (compositorDone(s)) break;
  }
#endif
  return compositorFinish(s);
}
#endif

vec4 resolvePixel(uint pixel) {
  uint count = lfbCount(pixel);
  if (count == 0u) return uBackground;
#if SORT == SORT_RBS_G
  gPixel = pixel;
  uint n = count;
  bool sorted = false;
#else
  uint n;
  bool sorted = loadFragments(pixel, n);
#endif
#if PRESORT
  uint begin;
  if (!sorted && templateFits(pixel, n, begin)) {
    atomicAdd(presortedPixels, 1u);
    return compositeTemplate(begin, n);
  }
#endif
  if (!sorted) {
#if SORT == SORT_IS
    insertionSort(0u, n);
#elif SORT == SORT_IMS
#if MAX_FRAGS > 32
    if (n > 32u)
      mergeSort(n);
    else
#endif
      insertionSort(0u, n);
#else
#if MAX_FRAGS > 32
    if (n > 32u) {
      for (uint b = 0u; b < n; b += 32u) rsSortBlock(b, min(32u, n - b));
      return mergeComposite(n);
    }
#endif
    rsSortBlock(0u, n);
#endif
  }
  return compositeSorted(n);
}
