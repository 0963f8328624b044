// Exclusive prefix sum on the GPU, in blocks of 1024 (256 threads x 4): SCAN writes each
// block's exclusive scan and its total; the totals are scanned the same way (recursively, by
// the caller); ADD then adds each block's offset. In place is allowed.
#include "GlShared.h"
#include "dispatch.glsl"

layout(local_size_x = 256) in;

layout(std430, binding = BINDING_SCAN_IN) buffer ScanIn { uint scanIn[]; };
layout(std430, binding = BINDING_SCAN_OUT) buffer ScanOut { uint scanOut[]; };
layout(std430, binding = BINDING_SCAN_SUMS) buffer ScanSums { uint scanSums[]; };
uniform uint uCount;

shared uint sTotals[256];

void main() {
  uint group = linearGroup();
  uint t = gl_LocalInvocationID.x;
  uint base = group * 1024u + t * 4u;
  // A whole group past the end leaves together, so no barrier waits on it.
  if (group * 1024u >= uCount) return;
#if SCAN_MODE == 0
  uint v[4];
  uint sum = 0u;
  for (uint i = 0u; i < 4u; ++i) {
    v[i] = base + i < uCount ? scanIn[base + i] : 0u;
    sum += v[i];
  }
  sTotals[t] = sum;
  barrier();
  // Hillis-Steele over the 256 thread totals.
  for (uint offset = 1u; offset < 256u; offset *= 2u) {
    uint add = t >= offset ? sTotals[t - offset] : 0u;
    barrier();
    sTotals[t] += add;
    barrier();
  }
  uint running = sTotals[t] - sum;  // exclusive
  for (uint i = 0u; i < 4u; ++i) {
    if (base + i < uCount) scanOut[base + i] = running;
    running += v[i];
  }
  if (t == 255u) scanSums[group] = sTotals[255];
#else
  uint add = scanSums[group];
  for (uint i = 0u; i < 4u; ++i)
    if (base + i < uCount) scanOut[base + i] += add;
#endif
}
