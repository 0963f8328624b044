// Capture: every fragment into the LFB. No depth test, no colour writes; early fragment tests
// stay off (the default) since nothing may be rejected before the shader stores.
// With EXACT_RASTER the interpolation is the CPU rasterizer's, bit for bit: edge functions of
// the snapped vertices at the pixel centre, converted to float, then glm's order of operations
// without fused multiply-adds; divisions in double, which rounds to the same float.
#include "lfb.glsl"
#include "shading.glsl"

#if EXACT_RASTER
flat in ivec3 gX;
flat in ivec3 gY;
flat in ivec3 gBias;
flat in vec3 gInvW;
flat in vec3 gDepthW;
flat in vec2 gUv0, gUv1, gUv2;
flat in vec3 gN0, gN1, gN2;
#else
in vec3 vNormal;
in vec2 vUv;
in float vDepth;
#endif

#if EXACT_RASTER
float dotCpu(vec3 a, vec3 b) {
  precise vec3 t = a * b;
  precise float r = t.x + t.y + t.z;
  return r;
}

float divideCpu(float a, float b) {
  return float(double(a) / double(b));
}

// The edge values of the CPU's triangle at pixel (px, py) in 24.8 fixed point, as floats.
double edgeAt(int i, double px, double py) {
  int a = (i + 1) % 3, b = (i + 2) % 3;
  return double(gX[b] - gX[a]) * (py - double(gY[a])) -
         double(gY[b] - gY[a]) * (px - double(gX[a]));
}

vec3 edgesAt(double px, double py) {
  return vec3(float(edgeAt(0, px, py)), float(edgeAt(1, px, py)), float(edgeAt(2, px, py)));
}

// The CPU's coverage test: inside every edge, and on an edge only if it is a top or left one.
bool cpuCovers(double px, double py) {
  for (int i = 0; i < 3; ++i)
    if (edgeAt(i, px, py) - double(gBias[i]) < 0.0lf) return false;
  return true;
}

vec2 uvAt(vec3 b) {
  precise vec3 uvw0 = vec3(gUv0.x, gUv1.x, gUv2.x) * gInvW;
  precise vec3 vvw0 = vec3(gUv0.y, gUv1.y, gUv2.y) * gInvW;
  float s = divideCpu(1.0, dotCpu(b, gInvW));
  precise vec2 r = vec2(dotCpu(b, uvw0), dotCpu(b, vvw0)) * s;
  return r;
}
#endif

void main() {
  uint pixel = lfbPixel(ivec2(gl_FragCoord.xy));
#if EXACT_RASTER
  ivec2 p = ivec2(gl_FragCoord.xy);
  double px = double(p.x) * 256.0lf + 128.0lf, py = double(p.y) * 256.0lf + 128.0lf;
  // GL rasterized the triangle grown a little: keep exactly the CPU's pixels.
  if (!cpuCovers(px, py)) discard;
  vec3 b = edgesAt(px, py);
  float perspective = dotCpu(b, gInvW);
  float depth = divideCpu(dotCpu(b, gDepthW), perspective);
  float s = divideCpu(1.0, perspective);
  precise vec3 l = b * gInvW * s;
  precise vec2 uv = l.x * gUv0 + l.y * gUv1 + l.z * gUv2;
  precise vec3 normal = l.x * gN0 + l.y * gN1 + l.z * gN2;
  // Forward differences to the next pixel centre, as the CPU takes them.
  precise vec2 dUvDx = uvAt(edgesAt(px + 256.0lf, py)) - uv;
  precise vec2 dUvDy = uvAt(edgesAt(px, py + 256.0lf)) - uv;
#else
  float depth = vDepth;
  vec2 uv = vUv;
  vec3 normal = vNormal;
  vec2 dUvDx = dFdxFine(vUv), dUvDy = -dFdyFine(vUv);  // window y points up here
#endif
  uint rgba = 0u;
#if LFB_PASS == 1 || (LFB_LAYOUT != LFB_LINEARIZED && LFB_LAYOUT != LFB_COALESCED)
  rgba = shadeFragment(uv, dUvDx, dUvDy, normal);
#endif
  lfbAdd(pixel, uvec2(rgba, floatBitsToUint(depth)));
}
