// The resolve as the thesis runs it: a full-screen triangle, one fragment per pixel (BMA: one
// draw per interval, under a stencil EQUAL test on the interval the mask pass wrote).
#include "resolve.glsl"

layout(location = 0) out vec4 outColor;
// BMA's stencil test must run before the shader: an invocation that stores (RBS-G sorts in
// place, PRESORT counts) would otherwise make the driver test late, after running every
// interval's program on every pixel.
layout(early_fragment_tests) in;

void main() {
  outColor = resolvePixel(lfbPixel(ivec2(gl_FragCoord.xy)));
}
