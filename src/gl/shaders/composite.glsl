// Compositing as in Composite.h, in linear light: straight sRGB8_ALPHA8 fragments decoded by
// Srgb.h's table, `over` back to front (overStep) or `under` front to back (UnderAccumulator),
// in float.
#include "GlShared.h"
#include "srgb.glsl"

uniform vec4 uBackground;
uniform float uEarlyExit;  // under only: stop below this visibility (0: exact)

struct Compositor {
  vec4 c;            // over: colour so far
  vec3 color;        // under: accumulated colour
  float visibility;  // under: product of (1 - alpha)
};

Compositor compositorBegin() {
  Compositor s;
  s.c = uBackground;
  s.color = vec3(0.0);
  s.visibility = 1.0;
  return s;
}

// Over takes fragments back to front, under front to back: the caller walks in that order.
// `precise` keeps each multiply and add separate, as the CPU's -ffp-contract=off does: a driver
// that fused them into FMAs would round differently from the CPU, and perhaps differently in
// the fragment and compute resolves.
void compositorAdd(inout Compositor s, uint rgba) {
  vec4 f = unpackSrgb8Alpha8(rgba);
#if COMPOSITE == COMPOSITE_OVER
  precise vec3 rgb = f.rgb * f.a + s.c.rgb * (1.0 - f.a);
  precise float a = f.a + s.c.a * (1.0 - f.a);
  s.c = vec4(rgb, a);
#else
  precise vec3 color = s.color + f.rgb * (f.a * s.visibility);
  precise float visibility = s.visibility * (1.0 - f.a);
  s.color = color;
  s.visibility = visibility;
#endif
}

// Under with early exit: the rest of the list is hidden enough to stop (not exact).
bool compositorDone(Compositor s) {
  return s.visibility < uEarlyExit;
}

vec4 compositorFinish(Compositor s) {
#if COMPOSITE == COMPOSITE_OVER
  return s.c;
#else
  precise vec3 color = s.color + uBackground.rgb * s.visibility;
  precise float alpha = 1.0 - s.visibility * (1.0 - uBackground.a);
  return vec4(color, alpha);
#endif
}
