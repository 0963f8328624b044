// What the resolve needs to know of the per-pixel counts, reduced on the GPU so that a frame
// reads back a few words instead of every pixel's count: the peak, the covered pixels, the
// stored and counted fragments (they differ where the brute force LFB ran out of layers), what
// the MAX_FRAGS cap drops, and BMA's interval histogram of the capped counts. Each work group
// sums in shared memory and adds its totals once. Fragment totals are 64 bits, as low and high
// words with a carry: a deep 16384x16384 frame passes 2^32, and a brute force count has no
// memory to bound it.
#include "lfb.glsl"
#include "dispatch.glsl"

#define SUMMARY_INTERVALS 32

layout(local_size_x = 256) in;
layout(std430, binding = 15) buffer CountSummary {
  uint summaryPeak;          // of the stored counts, before the cap
  uint summaryPixels;        // with at least one fragment
  uint summaryOverLayers;    // pixels that counted more than the brute force's layers
  uint summaryOverCap;       // pixels beyond the cap
  uvec2 summaryStored;       // fragments stored (low, high)
  uvec2 summaryCounted;      // fragments counted (brute force: before its layers)
  uvec2 summaryDroppedByCap; // fragments beyond the cap
  uvec2 summaryPad;
  uint summaryIntervals[SUMMARY_INTERVALS];
};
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
    atomicMax(summaryPeak, sPeak);
    atomicAdd(summaryPixels, sPixels);
    atomicAdd(summaryOverLayers, sOverLayers);
    atomicAdd(summaryOverCap, sOverCap);
    ATOMIC_ADD64(summaryStored.x, summaryStored.y, sStored[0])
    atomicAdd(summaryStored.y, sStored[1]);
    ATOMIC_ADD64(summaryCounted.x, summaryCounted.y, sCounted[0])
    atomicAdd(summaryCounted.y, sCounted[1]);
    ATOMIC_ADD64(summaryDroppedByCap.x, summaryDroppedByCap.y, sDroppedByCap[0])
    atomicAdd(summaryDroppedByCap.y, sDroppedByCap[1]);
  }
  if (t < uint(SUMMARY_INTERVALS) && sIntervals[t] > 0u) atomicAdd(summaryIntervals[t], sIntervals[t]);
}
