// The resolve as a compute dispatch, for GPUs whose fragment stage is the narrow part (compute
// chips such as the H100 have few ROPs). BASE and RBS-G: one invocation per pixel of 8x8
// tiles. BMA (BMA_LIST 1): one invocation per pixel of an interval's list, which
// bma_bin.comp filled, so each interval's program runs only where it applies, as the stencil
// test achieves for the fragment resolve.
#include "resolve.glsl"
#include "dispatch.glsl"

layout(rgba32f, binding = BINDING_RESOLVE_IMAGE) uniform writeonly image2D uImage;

#if BMA_LIST
layout(local_size_x = 64) in;
layout(std430, binding = BINDING_INTERVAL_PIXELS) readonly buffer IntervalPixels { uint intervalPixels[]; };
uniform uint uListBegin;  // this interval's first entry in intervalPixels
uniform uint uListCount;

void main() {
  uint i = linearInvocation();
  if (i >= uListCount) return;
  uint pixel = intervalPixels[uListBegin + i];
  imageStore(uImage, ivec2(pixel % uLfbSize.x, pixel / uLfbSize.x), resolvePixel(pixel));
}
#else
layout(local_size_x = 8, local_size_y = 8) in;

void main() {
  uvec2 c = gl_GlobalInvocationID.xy;
  if (c.x >= uLfbSize.x || c.y >= uLfbSize.y) return;
  imageStore(uImage, ivec2(c), resolvePixel(lfbPixel(ivec2(c))));
}
#endif
