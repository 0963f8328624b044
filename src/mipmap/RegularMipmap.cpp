#include "mipmap/RegularMipmap.h"

#include <tbb/parallel_for.h>

#include <cmath>

#include "deepimage/Composite.h"
#include "deepimage/Srgb.h"

namespace deepimage::mipmap {

Image compositeSorted(const DeepImage& image, glm::vec4 background) {
  Image out(image.width(), image.height());
  tbb::parallel_for(0, image.height(), [&](int y) {
    for (int x = 0; x < image.width(); ++x) {
      const size_t p = size_t(y) * size_t(image.width()) + size_t(x);
      out.pixels[p] = compositeUnder(image.pixel(p), background);
    }
  });
  return out;
}

Image boxFilterHalf(const Image& image) {
  Image out((image.width + 1) / 2, (image.height + 1) / 2);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      glm::vec4 sum(0.0f);
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const int sx = 2 * x + dx, sy = 2 * y + dy;
          if (sx < image.width && sy < image.height) sum += image.at(sx, sy);
        }
      out.at(x, y) = 0.25f * sum;
    }
  return out;
}

std::vector<Image> regularMipmap(const Image& image) {
  std::vector<Image> levels;
  const Image* below = &image;
  while (below->width > 1 || below->height > 1) {
    levels.push_back(boxFilterHalf(*below));
    below = &levels.back();
  }
  return levels;
}

Image encodeSrgbForCompare(const Image& linear) {
  Image out(linear.width, linear.height);
  for (size_t i = 0; i < linear.pixels.size(); ++i) {
    const glm::vec4 c = glm::clamp(linear.pixels[i], 0.0f, 1.0f);
    // Straight colour to 8-bit sRGB, then premultiplied again by the 8-bit alpha, as a PNG
    // is read over black.
    const float a = std::round(c.a * 255.0f) / 255.0f;
    const glm::vec3 straight = c.a > 0.0f ? glm::vec3(c) / c.a : glm::vec3(0.0f);
    glm::vec3 s;
    for (int k = 0; k < 3; ++k) s[k] = float(encodeSrgb8(straight[k])) / 255.0f;
    out.pixels[i] = glm::vec4(s * a, a);
  }
  return out;
}

}  // namespace deepimage::mipmap
