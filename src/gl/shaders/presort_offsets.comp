// PRESORT's template sizes (thesis section 6.3): each 16x16 tile's centre pixel's count, or 0
// where its list is too long for a template (beyond MAX_FRAGS or 65535). The caller scans
// them into each template's first entry, in place, so no count leaves the GPU.
#include "lfb.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = BINDING_PRESORT_OFFSETS) writeonly buffer PresortOffsets { uint presortOffsets[]; };
uniform uvec2 uTiles;  // tiles across, down
uniform uint uLimit;

void main() {
  uint tile = gl_GlobalInvocationID.x;
  if (tile >= uTiles.x * uTiles.y) return;
  // The tile's centre, clamped into the image for partial tiles at the edges.
  uint x = min((tile % uTiles.x) * 16u + 8u, uLfbSize.x - 1u);
  uint y = min((tile / uTiles.x) * 16u + 8u, uLfbSize.y - 1u);
  uint n = lfbCount(y * uLfbSize.x + x);
  presortOffsets[tile] = n <= uLimit ? n : 0u;
}
