// The coalesced LFB's allocation (thesis Algorithm 3): the longest list of each block of 32
// tiled pixels, a max-reduction whose results are then prefix-summed into block offsets.
#include "dispatch.glsl"

layout(local_size_x = 256) in;

layout(std430, binding = 0) buffer Counts { uint counts[]; };
layout(std430, binding = 1) buffer BlockMax { uint blockMax[]; };
uniform uint uBlocks;

void main() {
  uint b = linearInvocation();
  if (b >= uBlocks) return;
  uint m = 0u;
  for (uint i = 0u; i < 32u; ++i) m = max(m, counts[b * 32u + i]);
  blockMax[b] = m;
}
