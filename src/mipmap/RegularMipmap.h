#pragma once
// The baselines a deep mipmap is measured against (thesis Fig 7.17, 7.20): composite the deep
// image, then box-filter the flat image 2x2 at a time (a regular mipmap); and a deep mipmap
// level composited on its own.
#include <glm/glm.hpp>
#include <vector>

#include "deepimage/DeepImage.h"
#include "deepimage/Image.h"

namespace deepimage::mipmap {

// Every pixel's sorted fragments composited front to back over the background (linear,
// premultiplied; transparent black by default).
Image compositeSorted(const DeepImage& image, glm::vec4 background = glm::vec4(0.0f));

// The 2x2 box filter: half the size (rounded up); a tile's pixels outside the image count as
// transparent black, as a deep tile's missing pixels cover nothing.
Image boxFilterHalf(const Image& image);

// Levels 1 to 1x1 of the regular mipmap: result[i] is level i + 1.
std::vector<Image> regularMipmap(const Image& image);

// Linear premultiplied colour to what an 8-bit sRGB PNG over black shows, codes / 255: the
// values ImageMagick's `compare -metric fuzz` measures on screenshots (thesis Fig 7.20).
Image encodeSrgbForCompare(const Image& linear);

}  // namespace deepimage::mipmap
