// Shared by every shader: fragments as uvec2 (x = RGBA8, y = depth bits), which is the CPU's
// Fragment read as two 32-bit words, and its total order: depth bits, then colour.
const uvec2 kMaxKey = uvec2(0xffffffffu, 0xffffffffu);

bool keyLess(uvec2 a, uvec2 b) {
  return a.y < b.y || (a.y == b.y && a.x < b.x);
}

// BMA intervals, as bmaInterval() in Technique.h: 1-8 is 0, 9-16 is 1, 17-32 is 2, ...
uint bmaInterval(uint count) {
  uint i = 0u;
  for (uint top = 8u; top < count; top *= 2u) ++i;
  return i;
}
