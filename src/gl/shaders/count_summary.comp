// What the resolve needs to know of the per-pixel counts, reduced on the GPU so that a frame
// reads back a few words instead of every pixel's count: the peak, the covered pixels, the
// stored and counted fragments (they differ where the brute force LFB ran out of layers), what
// the MAX_FRAGS cap drops, and BMA's interval histogram of the capped counts. Each work group
// sums in shared memory and adds its totals once.
#include "lfb.glsl"
#include "dispatch.glsl"

#define SUMMARY_INTERVALS 32

layout(local_size_x = 256) in;
layout(std430, binding = 15) buffer CountSummary {
  uint summaryPeak;            // of the stored counts, before the cap
  uint summaryPixels;          // with at least one fragment
  uint summaryStored;          // fragments stored
  uint summaryCounted;         // fragments counted (brute force: before its layers)
  uint summaryOverLayers;      // pixels that counted more than the brute force's layers
  uint summaryOverCap;         // pixels beyond the cap
  uint summaryDroppedByCap;    // fragments beyond the cap
  uint summaryPad;
  uint summaryIntervals[SUMMARY_INTERVALS];
};
uniform uint uMaxFrags;

shared uint sPeak, sPixels, sStored, sCounted, sOverLayers, sOverCap, sDroppedByCap;
shared uint sIntervals[SUMMARY_INTERVALS];

void main() {
  uint t = gl_LocalInvocationID.x;
  if (t == 0u) {
    sPeak = 0u;
    sPixels = 0u;
    sStored = 0u;
    sCounted = 0u;
    sOverLayers = 0u;
    sOverCap = 0u;
    sDroppedByCap = 0u;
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
      atomicAdd(sStored, n);
      atomicAdd(sCounted, counted);
      if (n > uMaxFrags) {
        atomicAdd(sOverCap, 1u);
        atomicAdd(sDroppedByCap, n - uMaxFrags);
      }
      atomicAdd(sIntervals[bmaInterval(min(n, uMaxFrags))], 1u);
    }
  }
  barrier();
  if (t == 0u && sPixels > 0u) {
    atomicMax(summaryPeak, sPeak);
    atomicAdd(summaryPixels, sPixels);
    atomicAdd(summaryStored, sStored);
    atomicAdd(summaryCounted, sCounted);
    atomicAdd(summaryOverLayers, sOverLayers);
    atomicAdd(summaryOverCap, sOverCap);
    atomicAdd(summaryDroppedByCap, sDroppedByCap);
  }
  if (t < uint(SUMMARY_INTERVALS) && sIntervals[t] > 0u) atomicAdd(summaryIntervals[t], sIntervals[t]);
}
