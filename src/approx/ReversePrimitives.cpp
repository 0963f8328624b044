// The scene's primitives in the opposite order, so that every pixel receives its fragments in
// the opposite arrival order: what the order-dependent approximations are measured against.
#include <algorithm>

#include "deepimage/ApproxOit.h"

namespace deepimage {

Scene reversePrimitiveOrder(Scene scene) {
  // The rasterizer delivers a pixel's fragments instance by instance, triangle by triangle
  // (CaptureSink.h): reversing both sequences reverses the whole (instance, triangle) order.
  std::reverse(scene.instances.begin(), scene.instances.end());
  for (Mesh& mesh : scene.meshes) {
    std::vector<uint32_t>& ix = mesh.indices;
    const size_t triangles = ix.size() / 3;
    for (size_t i = 0, j = triangles - 1; triangles > 0 && i < j; ++i, --j)
      std::swap_ranges(ix.begin() + long(3 * i), ix.begin() + long(3 * i + 3),
                       ix.begin() + long(3 * j));
  }
  return scene;
}

}  // namespace deepimage
