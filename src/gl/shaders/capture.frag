// Capture: every fragment into the LFB. No depth test, no colour writes; early fragment tests
// stay off (the default) since nothing may be rejected before the shader stores.
#include "lfb.glsl"
#include "shading.glsl"

in vec3 vNormal;
in vec2 vUv;
in float vDepth;

void main() {
  uint pixel = lfbPixel(ivec2(gl_FragCoord.xy));
  uint rgba = 0u;
#if LFB_PASS == 1 || (LFB_LAYOUT != LFB_LINEARIZED && LFB_LAYOUT != LFB_COALESCED)
  // Forward differences to the next pixel, as the CPU takes them.
  rgba = shadeFragment(vUv, dFdxFine(vUv), dFdyFine(vUv), vNormal);
#endif
  lfbAdd(pixel, uvec2(rgba, floatBitsToUint(vDepth)));
}
