#pragma once
// A flat RGBA float image, row 0 at the top: what a resolve produces.
#include <glm/glm.hpp>
#include <vector>

namespace deepimage {

struct Image {
  int width = 0;
  int height = 0;
  std::vector<glm::vec4> pixels;

  Image() = default;
  Image(int w, int h, glm::vec4 fill = glm::vec4(0.0f))
      : width(w), height(h), pixels(size_t(w) * size_t(h), fill) {}
  glm::vec4& at(int x, int y) { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
  const glm::vec4& at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
};

}  // namespace deepimage
