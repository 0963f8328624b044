// A k-buffer with tail blending: the nearest k fragments seen so far kept sorted; a fragment
// that is not among them (arriving behind all k, or pushed out by a nearer one) is blended
// `over` a tail colour in arrival order, as fixed-function blending would, and the tail lies
// behind the k. With no tail the k are composited by overStep like the exact resolve, to the bit.
#include <array>

#include "approx/ApproxMethods.h"
#include "deepimage/Composite.h"

namespace deepimage::approx {

glm::vec4 resolveKBuffer(uint32_t k, std::span<const Fragment> arrival, glm::vec4 background) {
  std::array<uint64_t, kMaxK> kept;
  uint32_t n = 0;
  glm::vec4 tail(0.0f);  // premultiplied
  for (const Fragment& fragment : arrival) {
    const uint64_t key = fragment.key();
    if (n == k) {
      if (key > kept[k - 1]) {
        tail = overStep(tail, fragment.rgba);
        continue;
      }
      tail = overStep(tail, Fragment::fromKey(kept[k - 1]).rgba);
      --n;
    }
    uint32_t i = n;
    for (; i > 0 && kept[i - 1] > key; --i) kept[i] = kept[i - 1];
    kept[i] = key;
    ++n;
  }
  // An empty tail (all zeros) leaves the background as it is, to the bit.
  glm::vec4 c(glm::vec3(tail) + glm::vec3(background) * (1.0f - tail.a),
              tail.a + background.a * (1.0f - tail.a));
  for (uint32_t i = n; i-- > 0;) c = overStep(c, Fragment::fromKey(kept[i]).rgba);
  return c;
}

}  // namespace deepimage::approx
