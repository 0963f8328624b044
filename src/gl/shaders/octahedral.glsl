// deepimage/Octahedral.h's encodeOctahedral in GLSL, operation for operation, so a GL geometry
// capture stores the CPU's normal bits: the divisions through double (whose quotient rounds to
// the float one), std::lround's halves away from zero decided on the exact fraction, no fused
// multiply-adds (`precise`). Needs shading.glsl's cpuClamp.

uint octahedralSnorm16(float v) {
  precise float s = cpuClamp(v, -1.0, 1.0) * 32767.0;
  float a = abs(s);
  float whole = floor(a);
  precise float fraction = a - whole;  // exact: |s| <= 32767
  float r = fraction >= 0.5 ? whole + 1.0 : whole;
  return uint(int(s < 0.0 ? -r : r)) & 0xffffu;
}

uint encodeOctahedral(vec3 n) {
  precise float l1 = abs(n.x) + abs(n.y) + abs(n.z);
  // Zero, NaN or infinite: (0, 0), which decodes as +z.
  if ((floatBitsToUint(l1) & 0x7fffffffu) >= 0x7f800000u || !(l1 > 0.0)) return 0u;
  vec3 m = vec3(float(double(n.x) / double(l1)), float(double(n.y) / double(l1)),
                float(double(n.z) / double(l1)));
  vec2 p = m.xy;
  if (m.z < 0.0) {
    vec2 signs = vec2(p.x >= 0.0 ? 1.0 : -1.0, p.y >= 0.0 ? 1.0 : -1.0);
    precise vec2 folded = (1.0 - abs(vec2(p.y, p.x))) * signs;
    p = folded;
  }
  return octahedralSnorm16(p.x) | (octahedralSnorm16(p.y) << 16);
}
