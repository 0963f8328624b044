// The CPU's FragmentShader (src/raster/FragmentShader.h) and Texture::sample in GLSL, in linear
// light: base colour x texture (texels decoded, then bilinear, linear between mip levels,
// repeat, LOD from the uv derivatives) x two-sided directional light + ambient; stored like
// packSrgb8Alpha8 (the uv and normal visualisations like packRgba8).
#include "GlShared.h"
#include "srgb.glsl"

uniform vec4 uColor;  // linear rgb, alpha already multiplied by opacity
uniform bool uTextured;
uniform vec2 uTexelsPerUv;
uniform int uMipLevels;
uniform int uTextureLevels;  // index of this texture's level 0 in texLevels
uniform vec3 uToLight;
uniform vec3 uLight;
uniform vec3 uAmbient;
// The CPU's mip chains, RGBA8 texels in one buffer with a table of levels (offset, width,
// height): filtering runs in the CPU's float arithmetic and each lane reads its own level
// (texelFetch from a mipmapped texture returned zeros for some lanes on llvmpipe when the lanes
// of a quad wanted different levels).
layout(std430, binding = BINDING_TEXELS) readonly buffer TexelData { uint texels[]; };
layout(std430, binding = BINDING_TEXTURE_LEVELS) readonly buffer TexLevels { uvec4 texLevels[]; };

vec4 texel(uvec4 level, int x, int y) {
  return unpackSrgb8Alpha8(texels[level.x + uint(y) * level.y + uint(x)]);
}

uint packRgba8(vec4 c) {
  precise vec4 v = clamp(c, 0.0, 1.0) * 255.0 + 0.5;
  uvec4 q = uvec4(v);
  return q.r | (q.g << 8) | (q.b << 16) | (q.a << 24);
}

// glm::dot: the products summed x, y, then z, nothing fused. GLSL's dot() leaves the order open
// (llvmpipe sums z first, rounding differently in about a third of cases; the lit term's moved
// an atrium fragment's blue a code), and `precise` need not reach inside a built-in.
float dotCpu(vec3 a, vec3 b) {
  precise vec3 t = a * b;
  precise float r = t.x + t.y + t.z;
  return r;
}
float dotCpu(vec2 a, vec2 b) {
  precise vec2 t = a * b;
  precise float r = t.x + t.y;
  return r;
}

vec3 safeNormalize(vec3 n) {
  precise float len2 = dotCpu(n, n);
  // std::sqrt and the division round correctly; GLSL's float sqrt and division need not
  // (llvmpipe's do not). Both through double, whose results round to the same floats.
  precise float len = float(sqrt(double(len2)));
  precise float inv = float(1.0lf / double(len));
  precise vec3 r = len2 > 0.0 ? n * inv : vec3(0.0, 0.0, 1.0);
  return r;
}

// NaN and max/clamp with the C++ library's semantics: compilers may fold isnan() away and GLSL
// leaves max(NaN, y) undefined, while std::max(NaN, y) is NaN and std::clamp(NaN, ..) is NaN.
bool isNanBits(float x) {
  return (floatBitsToUint(x) & 0x7fffffffu) > 0x7f800000u;
}
float cpuMax(float a, float b) {
  return a < b ? b : a;
}
float cpuClamp(float v, float lo, float hi) {
  return v < lo ? lo : (hi < v ? hi : v);
}

// MipLog2.h's mipLog2, operation for operation, so GL picks the CPU's mip levels and blends
// to the bit. The constants are the C++ floats' bits; the division goes through double,
// whose correctly rounded quotient rounds to the float one (53 >= 2 x 24 + 2 bits).
float mipLog2(float x) {
  uint bits = floatBitsToUint(x);
  uint mantissa = bits & 0x7fffffu;
  uint up = mantissa > 0x3504f3u ? 1u : 0u;
  int e = int((bits >> 23) & 0xffu) - 127 + int(up);
  precise float m = uintBitsToFloat(mantissa | ((127u - up) << 23));
  precise float s = float(double(m - 1.0) / double(m + 1.0));
  precise float s2 = s * s;
  precise float p = uintBitsToFloat(0x3e638e39u) * s2 + uintBitsToFloat(0x3e924925u);
  p = p * s2 + uintBitsToFloat(0x3ecccccdu);
  p = p * s2 + uintBitsToFloat(0x3f2aaaabu);
  p = p * s2 + 2.0;
  precise float r = float(e) + (s * p) * uintBitsToFloat(0x3fb8aa3bu);
  return r;
}

float cpuFract(float x) {
  if (isNanBits(x) || !(abs(x) < 8388608.0)) return 0.0;
  precise float r = x - floor(x);
  return r;
}

// GL_REPEAT texel pair along one axis, as wrapPair() in Texture.cpp.
void wrapPair(float t, int size, out int i0, out int i1, out float frac) {
  int i = int(floor(t));
  precise float f = t - float(i);
  frac = f;
  if (i < 0) i += size;
  if (i >= size) i -= size;
  i0 = i;
  i1 = (i + 1 == size) ? 0 : i + 1;
}

vec4 sampleLevel(int l, vec2 uv) {
  uvec4 level = texLevels[uTextureLevels + l];
  ivec2 size = ivec2(level.yz);
  // Texel centres at (i + 0.5) / size; v = 0 is the bottom row, stored rows run top down.
  precise float x = cpuFract(uv.x) * float(size.x) - 0.5;
  precise float y = cpuFract(1.0 - uv.y) * float(size.y) - 0.5;
  int x0, x1, y0, y1;
  float fx, fy;
  wrapPair(x, size.x, x0, x1, fx);
  wrapPair(y, size.y, y0, y1, fy);
  // The CPU's order of operations, without fused multiply-adds (`precise`).
  precise vec4 acc = texel(level, x0, y0) * ((1.0 - fx) * (1.0 - fy));
  acc += texel(level, x1, y0) * (fx * (1.0 - fy));
  acc += texel(level, x0, y1) * ((1.0 - fx) * fy);
  acc += texel(level, x1, y1) * (fx * fy);
  return acc;
}

vec4 sampleTexture(vec2 uv, float lod) {
  float maxLod = float(uMipLevels - 1);
  lod = isNanBits(lod) ? 0.0 : cpuClamp(lod, 0.0, maxLod);
  int l0 = int(lod);
  float t = lod - float(l0);
  vec4 a = sampleLevel(l0, uv);
  if (t <= 0.0 || l0 + 1 >= uMipLevels) return a;
  vec4 b = sampleLevel(l0 + 1, uv);
  precise vec4 r = a + (b - a) * t;
  return r;
}

uint shadeFragment(vec2 uv, vec2 dUvDx, vec2 dUvDy, vec3 normal) {
#if SHADING == SHADING_UV
  return packRgba8(vec4(uv - floor(uv), 0.0, 1.0));
#elif SHADING == SHADING_NORMAL
  return packRgba8(vec4(safeNormalize(normal) * 0.5 + 0.5, 1.0));
#elif SHADING == SHADING_CONSTANT
  return packSrgb8Alpha8(uColor);
#else
  precise vec4 c = uColor;
  if (uTextured) {
    precise vec2 dx = dUvDx * uTexelsPerUv;
    precise vec2 dy = dUvDy * uTexelsPerUv;
    precise float rho2 = cpuMax(dotCpu(dx, dx), dotCpu(dy, dy));
    c *= sampleTexture(uv, rho2 > 0.0 ? 0.5 * mipLog2(rho2) : 0.0);
  }
#if SHADING == SHADING_LIT
  precise float diffuse = abs(dotCpu(safeNormalize(normal), uToLight));
  c = vec4(c.rgb * (uAmbient + uLight * diffuse), c.a);
#endif
  return packSrgb8Alpha8(c);
#endif
}
