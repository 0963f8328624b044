// Copies every pixel's list, in the layout's storage order, into one packed array at the
// pixel's offset: the canonical DeepImage form, read back for --deep-out and for tests.
#include "lfb.glsl"
#include "dispatch.glsl"

layout(local_size_x = 256) in;
layout(std430, binding = BINDING_EXPORT_OFFSETS) readonly buffer ExportOffsets { uint exportOffsets[]; };
layout(std430, binding = BINDING_EXPORT_DATA) writeonly buffer ExportData { uvec2 exportData[]; };
#if LFB_GEOMETRY
layout(std430, binding = BINDING_EXPORT_NORMALS) writeonly buffer ExportNormals { uint exportNormals[]; };
#endif

void main() {
  uint pixel = linearInvocation();
  if (pixel >= uLfbSize.x * uLfbSize.y) return;
  uint o = exportOffsets[pixel];
  for (LfbIter it = lfbBegin(pixel); lfbValid(it); lfbNext(it)) {
#if LFB_GEOMETRY
    exportNormals[o] = lfbLoadNormal(it);
#endif
    exportData[o++] = lfbLoad(it);
  }
}
