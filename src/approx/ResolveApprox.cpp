// The approximations over a whole deep image: pixels are independent, so any split over threads
// gives the same image.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "deepimage/ApproxOit.h"

namespace deepimage {

Image resolveApprox(const DeepImage& arrival, glm::vec4 background,
                    const ApproxTechnique& technique) {
  Image image(arrival.width(), arrival.height(), background);
  tbb::parallel_for(tbb::blocked_range<size_t>(0, arrival.pixelCount(), 1024),
                    [&](const tbb::blocked_range<size_t>& r) {
                      for (size_t p = r.begin(); p != r.end(); ++p)
                        if (arrival.count(p) > 0)
                          image.pixels[p] =
                              resolveApproxPixel(technique, arrival.pixel(p), background);
                    });
  return image;
}

}  // namespace deepimage
