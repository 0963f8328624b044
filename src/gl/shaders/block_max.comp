// The coalesced LFB's allocation (thesis Algorithm 3): the longest list of each block of 32
// tiled pixels, a max-reduction whose results are then prefix-summed into block offsets.
#include "GlShared.h"
#include "dispatch.glsl"

layout(local_size_x = 256) in;

layout(std430, binding = BINDING_LFB_COUNTS) buffer Counts { uint counts[]; };
layout(std430, binding = BINDING_BLOCK_MAX) buffer BlockMax { uint blockMax[]; };
uniform uint uBlocks;

void main() {
  uint b = linearInvocation();
  if (b >= uBlocks) return;
  uint m = 0u;
  for (uint i = 0u; i < uint(LFB_BLOCK_PIXELS); ++i)
    m = max(m, counts[b * uint(LFB_BLOCK_PIXELS) + i]);
  blockMax[b] = m;
}
