// The CPU's FragmentShader (src/raster/FragmentShader.h) and Texture::sample in GLSL: base
// colour x texture (bilinear, linear between mip levels, repeat, LOD from the uv derivatives)
// x two-sided directional light + ambient; packed to RGBA8 like packRgba8.
#define SHADING_LIT 0
#define SHADING_UNLIT 1
#define SHADING_UV 2
#define SHADING_NORMAL 3

uniform vec4 uColor;  // rgb, alpha already multiplied by opacity
uniform bool uTextured;
uniform vec2 uTexelsPerUv;
uniform int uMipLevels;
uniform vec3 uToLight;
uniform vec3 uLight;
uniform vec3 uAmbient;
// The CPU's mip chain, as integers so that filtering runs in the same float arithmetic.
layout(binding = 0) uniform usampler2D uTexture;

uint packRgba8(vec4 c) {
  uvec4 q = uvec4(clamp(c, 0.0, 1.0) * 255.0 + 0.5);
  return q.r | (q.g << 8) | (q.b << 16) | (q.a << 24);
}

vec3 safeNormalize(vec3 n) {
  float len2 = dot(n, n);
  return len2 > 0.0 ? n * (1.0 / sqrt(len2)) : vec3(0.0, 0.0, 1.0);
}

float cpuFract(float x) {
  if (!(abs(x) < 8388608.0)) return 0.0;
  return x - floor(x);
}

// GL_REPEAT texel pair along one axis, as wrapPair() in Texture.cpp.
void wrapPair(float t, int size, out int i0, out int i1, out float frac) {
  int i = int(floor(t));
  frac = t - float(i);
  if (i < 0) i += size;
  if (i >= size) i -= size;
  i0 = i;
  i1 = (i + 1 == size) ? 0 : i + 1;
}

vec4 sampleLevel(int level, vec2 uv) {
  ivec2 size = textureSize(uTexture, level);
  // Texel centres at (i + 0.5) / size; v = 0 is the bottom row, stored rows run top down.
  float x = cpuFract(uv.x) * float(size.x) - 0.5;
  float y = cpuFract(1.0 - uv.y) * float(size.y) - 0.5;
  int x0, x1, y0, y1;
  float fx, fy;
  wrapPair(x, size.x, x0, x1, fx);
  wrapPair(y, size.y, y0, y1, fy);
  vec4 acc = vec4(texelFetch(uTexture, ivec2(x0, y0), level)) * ((1.0 - fx) * (1.0 - fy));
  acc += vec4(texelFetch(uTexture, ivec2(x1, y0), level)) * (fx * (1.0 - fy));
  acc += vec4(texelFetch(uTexture, ivec2(x0, y1), level)) * ((1.0 - fx) * fy);
  acc += vec4(texelFetch(uTexture, ivec2(x1, y1), level)) * (fx * fy);
  return acc * (1.0 / 255.0);
}

vec4 sampleTexture(vec2 uv, float lod) {
  float maxLod = float(uMipLevels - 1);
  lod = isnan(lod) ? 0.0 : clamp(lod, 0.0, maxLod);
  int l0 = int(lod);
  float t = lod - float(l0);
  vec4 a = sampleLevel(l0, uv);
  if (t <= 0.0 || l0 + 1 >= uMipLevels) return a;
  vec4 b = sampleLevel(l0 + 1, uv);
  return a + (b - a) * t;
}

uint shadeFragment(vec2 uv, vec2 dUvDx, vec2 dUvDy, vec3 normal) {
#if SHADING == SHADING_UV
  return packRgba8(vec4(uv - floor(uv), 0.0, 1.0));
#elif SHADING == SHADING_NORMAL
  return packRgba8(vec4(safeNormalize(normal) * 0.5 + 0.5, 1.0));
#else
  vec4 c = uColor;
  if (uTextured) {
    vec2 dx = dUvDx * uTexelsPerUv;
    vec2 dy = dUvDy * uTexelsPerUv;
    float rho2 = max(dot(dx, dx), dot(dy, dy));
    c *= sampleTexture(uv, rho2 > 0.0 ? 0.5 * log2(rho2) : 0.0);
  }
#if SHADING == SHADING_LIT
  float diffuse = abs(dot(safeNormalize(normal), uToLight));
  c = vec4(c.rgb * (uAmbient + uLight * diffuse), c.a);
#endif
  return packRgba8(c);
#endif
}
