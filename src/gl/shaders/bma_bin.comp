// BMA for the compute resolve (thesis section 4.3, without a stencil buffer): appends each
// covered pixel to the list of its depth-complexity interval. intervalCursors starts at each
// interval's first entry (exclusive sums of the interval histogram, from the CPU's counts).
// Pixels next to each other in a workgroup mostly take neighbouring entries, which keeps an
// interval's dispatch close to the LFB's storage order.
#include "lfb.glsl"
#include "dispatch.glsl"

layout(local_size_x = 256) in;
layout(std430, binding = BINDING_INTERVAL_PIXELS) writeonly buffer IntervalPixels { uint intervalPixels[]; };
layout(std430, binding = BINDING_INTERVAL_CURSORS) buffer IntervalCursors { uint intervalCursors[]; };
uniform uint uMaxFrags;  // the MAX_FRAGS cap: counts beyond it resolve as the cap

void main() {
  uint pixel = linearInvocation();
  if (pixel >= uLfbSize.x * uLfbSize.y) return;
  uint n = min(lfbCount(pixel), uMaxFrags);
  if (n == 0u) return;
  intervalPixels[atomicAdd(intervalCursors[bmaInterval(n)], 1u)] = pixel;
}
