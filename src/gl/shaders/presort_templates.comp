// PRESORT templates (thesis section 6.3): the centre pixel of each 16x16 tile is sorted and the
// storage index of its i-th nearest fragment kept, as resolve/Presort.cpp does: a stable
// insertion sort of (key, index) pairs, in global memory since lists can be long.
#include "lfb.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = BINDING_PRESORT_OFFSETS) readonly buffer PresortOffsets { uint presortOffsets[]; };
layout(std430, binding = BINDING_PRESORT_KEYS) buffer PresortKeys { uvec2 presortKeys[]; };
layout(std430, binding = BINDING_PRESORT_PERM) buffer PresortPerm { uint presortPerm[]; };
uniform uvec2 uTiles;  // tiles across, down

void main() {
  uint tile = gl_GlobalInvocationID.x;
  if (tile >= uTiles.x * uTiles.y) return;
  uint begin = presortOffsets[tile];
  uint n = presortOffsets[tile + 1u] - begin;
  if (n == 0u) return;
  // The tile's centre, clamped into the image for partial tiles at the edges.
  uint x = min((tile % uTiles.x) * 16u + 8u, uLfbSize.x - 1u);
  uint y = min((tile / uTiles.x) * 16u + 8u, uLfbSize.y - 1u);
  LfbIter it = lfbBegin(y * uLfbSize.x + x);
  for (uint i = 0u; i < n && lfbValid(it); ++i, lfbNext(it)) {
    presortKeys[begin + i] = lfbLoad(it);
    presortPerm[begin + i] = i;
  }
  for (uint i = 1u; i < n; ++i) {
    uvec2 k = presortKeys[begin + i];
    uint p = presortPerm[begin + i];
    uint j = i;
    while (j > 0u) {
      uvec2 prev = presortKeys[begin + j - 1u];
      if (!keyLess(k, prev)) break;  // equal keys keep storage order: a stable sort
      presortKeys[begin + j] = prev;
      presortPerm[begin + j] = presortPerm[begin + j - 1u];
      --j;
    }
    presortKeys[begin + j] = k;
    presortPerm[begin + j] = p;
  }
}
