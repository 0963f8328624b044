// Capture: every fragment into the LFB. No depth test, no colour writes; early fragment tests
// stay off (the default) since nothing may be rejected before the shader stores.
// With EXACT_RASTER the interpolation is the CPU rasterizer's, bit for bit: edge functions of
// the snapped vertices at the pixel centre, converted to float, then glm's order of operations
// without fused multiply-adds; divisions in double, which rounds to the same float.
#include "lfb.glsl"
#include "shading.glsl"
#if LFB_GEOMETRY
#include "octahedral.glsl"
// The geometry capture's normal, as the CPU rasterizer's: the vertex normals turned into eye
// space (the view's rotation, glm's mat3 * vec3 order) and interpolated perspective-correct.
uniform mat3 uEyeRotation;
vec3 toEye(vec3 n) {
  precise vec3 r = uEyeRotation[0] * n.x + uEyeRotation[1] * n.y + uEyeRotation[2] * n.z;
  return r;
}
#endif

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
float divideCpu(float a, float b) {
  return float(double(a) / double(b));
}

// Edge function i of the CPU's triangle at pixel centre (px, py) in its sub-pixel fixed point,
// as a 64-bit integer (hi, lo): the CPU's int64 arithmetic. With 14 sub-pixel bits and the
// guard band, products reach 2^57, past what a double holds exactly, so coverage is decided
// on integers (GLSL has no int64 in 4.5 core; imulExtended gives the 32 x 32 -> 64 product).
void edge64(int i, int px, int py, out int hi, out uint lo) {
  int a = (i + 1) % 3, b = (i + 2) % 3;
  int h1, l1, h2, l2;
  imulExtended(gX[b] - gX[a], py - gY[a], h1, l1);
  imulExtended(gY[b] - gY[a], px - gX[a], h2, l2);
  uint borrow;
  lo = usubBorrow(uint(l1), uint(l2), borrow);
  hi = h1 - h2 - int(borrow);
}

// The edge values as the CPU converts them: int64 to float (through double, exact below 2^53).
vec3 edgesAt(int px, int py) {
  vec3 e;
  for (int i = 0; i < 3; ++i) {
    int hi;
    uint lo;
    edge64(i, px, py, hi, lo);
    e[i] = float(double(hi) * 4294967296.0lf + double(lo));
  }
  return e;
}

// The CPU's coverage test: inside every edge, and on an edge only if it is a top or left one
// (edge - bias >= 0, with bias 0 or 1).
bool cpuCovers(int px, int py) {
  for (int i = 0; i < 3; ++i) {
    int hi;
    uint lo;
    edge64(i, px, py, hi, lo);
    bool nonNegative = hi >= 0;
    bool positive = hi > 0 || (hi == 0 && lo != 0u);
    if (!(gBias[i] == 0 ? nonNegative : positive)) return false;
  }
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
  int px = p.x * SUBPIXEL + SUBPIXEL / 2, py = p.y * SUBPIXEL + SUBPIXEL / 2;
  // GL rasterized the triangle grown a little: keep exactly the CPU's pixels.
  if (!cpuCovers(px, py)) discard;
  vec3 b = edgesAt(px, py);
  float perspective = dotCpu(b, gInvW);
  float depth = divideCpu(dotCpu(b, gDepthW), perspective);
  float s = divideCpu(1.0, perspective);
  precise vec3 l = b * gInvW * s;
  precise vec2 uv = l.x * gUv0 + l.y * gUv1 + l.z * gUv2;
  precise vec3 normal = l.x * gN0 + l.y * gN1 + l.z * gN2;
#if LFB_GEOMETRY
  precise vec3 eyeNormal = l.x * toEye(gN0) + l.y * toEye(gN1) + l.z * toEye(gN2);
  lfbNormal = encodeOctahedral(eyeNormal);
#endif
  // Forward differences to the next pixel centre, as the CPU takes them.
  precise vec2 dUvDx = uvAt(edgesAt(px + SUBPIXEL, py)) - uv;
  precise vec2 dUvDy = uvAt(edgesAt(px, py + SUBPIXEL)) - uv;
#else
  float depth = vDepth;
  vec2 uv = vUv;
  vec3 normal = vNormal;
  vec2 dUvDx = dFdxFine(vUv), dUvDy = -dFdyFine(vUv);  // window y points up here
#if LFB_GEOMETRY
  lfbNormal = encodeOctahedral(toEye(vNormal));  // GL's interpolation: not the CPU's bits
#endif
#endif
  uint rgba = 0u;
#if LFB_PASS == 1 || (LFB_LAYOUT != LFB_LINEARIZED && LFB_LAYOUT != LFB_COALESCED)
  rgba = shadeFragment(uv, dUvDx, dUvDy, normal);
#endif
  lfbAdd(pixel, uvec2(rgba, floatBitsToUint(depth)));
}
