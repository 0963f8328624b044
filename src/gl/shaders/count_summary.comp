// What the resolve needs to know of the per-pixel counts, reduced on the GPU so that a frame
// reads back a few words instead of every pixel's count: the peak, the covered pixels, the
// stored and counted fragments (they differ where the brute force LFB ran out of layers), what
// the MAX_FRAGS cap drops, and BMA's interval histogram of the capped counts. Each work group
// sums in shared memory and adds its totals once. Fragment totals are 64 bits, as low and high
// words with a carry: a deep 16384x16384 frame passes 2^32, and a brute force count has no
// memory to bound it.
#include "lfb.glsl"
#include "dispatch.glsl"

layout(local_size_x = 256) in;
// GlShared.h's CountSummary, which C++ reads back.
layout(std430, binding = BINDING_COUNT_SUMMARY) buffer CountSummaryBuffer { CountSummary summary; };
uniform uint uMaxFrags;

shared uint sPeak, sPixels, sOverLayers, sOverCap;
shared uint sStored[2], sCounted[2], sDroppedByCap[2];
shared uint sIntervals[SUMMARY_INTERVALS];

// Adds V to the 64-bit total in LO and HI (shared or buffer variables: GLSL passes neither by
// reference, hence a macro).
#define ATOMIC_ADD64(LO, HI, V)                      \
  {                                                  \
    uint v_ = (V);                                   \
    if (atomicAdd(LO, v_) > 0xffffffffu - v_) atomicAdd(HI, 1u); \
  }

void main() {
  uint t = gl_LocalInvocationID.x;
  if (t == 0u) {
    sPeak = 0u;
    sPixels = 0u;
    sOverLayers = 0u;
    sOverCap = 0u;
    sStored[0] = sStored[1] = 0u;
    sCounted[0] = sCounted[1] = 0u;
    sDroppedByCap[0] = sDroppedByCap[1] = 0u;
  }
  if (t < uint(SUMMARY_INTERVALS)) sIntervals[t] = 0u;
  barrier();
  uint pixel = linearInvocation();
  if (pixel < uLfbSize.x * uLfbSize.y) {
    uint counted = lfbCounts[lfbCountIndex(pixel)];
    uint n = lfbCount(pixel);
    if (counted > n) atomicAdd(sOverLayers, 1u);
    if (n > 0u) {
      atomicMax(sPeak, n);
      atomicAdd(sPixels, 1u);
      ATOMIC_ADD64(sStored[0], sStored[1], n)
      ATOMIC_ADD64(sCounted[0], sCounted[1], counted)
      if (n > uMaxFrags) {
        atomicAdd(sOverCap, 1u);
        ATOMIC_ADD64(sDroppedByCap[0], sDroppedByCap[1], n - uMaxFrags)
      }
      atomicAdd(sIntervals[bmaInterval(min(n, uMaxFrags))], 1u);
    }
  }
  barrier();
  if (t == 0u && sPixels > 0u) {
    atomicMax(summary.peak, sPeak);
    atomicAdd(summary.pixels, sPixels);
    atomicAdd(summary.overLayers, sOverLayers);
    atomicAdd(summary.overCap, sOverCap);
    ATOMIC_ADD64(summary.stored[0], summary.stored[1], sStored[0])
    atomicAdd(summary.stored[1], sStored[1]);
    ATOMIC_ADD64(summary.counted[0], summary.counted[1], sCounted[0])
    atomicAdd(summary.counted[1], sCounted[1]);
    ATOMIC_ADD64(summary.droppedByCap[0], summary.droppedByCap[1], sDroppedByCap[0])
    atomicAdd(summary.droppedByCap[1], sDroppedByCap[1]);
  }
  if (t < uint(SUMMARY_INTERVALS) && sIntervals[t] > 0u)
    atomicAdd(summary.intervals[t], sIntervals[t]);
}
