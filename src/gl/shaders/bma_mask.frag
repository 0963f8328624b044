// BMA mask (thesis section 4.3): keeps only the pixels whose depth complexity falls in
// uInterval; the stencil op writes the interval's reference where this fragment survives.
#include "lfb.glsl"

uniform uint uInterval;
uniform uint uMaxFrags;  // the MAX_FRAGS cap: counts beyond it resolve as the cap

void main() {
  uint n = min(lfbCount(lfbPixel(ivec2(gl_FragCoord.xy))), uMaxFrags);
  if (n == 0u || bmaInterval(n) != uInterval) discard;
}
