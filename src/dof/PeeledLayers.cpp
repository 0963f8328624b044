#include "dof/PeeledLayers.h"

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "deepimage/DofHdr.h"
#include "deepimage/Error.h"
#include "deepimage/Fragment.h"

namespace deepimage::dof {

glm::vec4 texelColour(uint32_t rgba, uint32_t hdr) {
  const glm::vec4 c = unpackSrgb8Alpha8(rgba);
  return hdr ? c + glm::vec4(unpackRgb9e5(hdr), 0.0f) : c;
}

PeeledLayers peelLayers(const DeepImage& sorted, int layers, std::span<const uint32_t> hdr) {
  if (layers < 1 || layers > 64) throw Error("depth peeling: layers must be between 1 and 64");
  if (!hdr.empty() && hdr.size() != sorted.fragmentCount())
    throw Error("depth of field: the HDR stream must have one value a fragment");
  PeeledLayers out;
  out.width = sorted.width();
  out.height = sorted.height();
  out.count = layers;
  out.texels.resize(sorted.pixelCount() * size_t(layers));
  using Range = std::pair<float, float>;  // nearest w, farthest nonzero w
  const Range range = tbb::parallel_reduce(
      tbb::blocked_range<int>(0, out.height), Range{0.0f, INFINITY},
      [&](const tbb::blocked_range<int>& rows, Range r) {
        for (int y = rows.begin(); y < rows.end(); ++y)
          for (int x = 0; x < out.width; ++x) {
            const size_t p = size_t(y) * size_t(out.width) + size_t(x);
            const auto fragments = sorted.pixel(p);
            for (size_t i = 1; i < fragments.size(); ++i)
              if (fragments[i].depth < fragments[i - 1].depth)
                throw Error("depth of field needs a sorted deep image");
            const size_t kept = std::min(fragments.size(), size_t(layers));
            for (size_t k = 0; k < kept; ++k) {
              const float w = 1.0f / fragments[k].depth;
              if (!(w > 0.0f && std::isfinite(w)))
                throw Error("depth of field needs positive, finite fragment depths");
              const uint32_t extra = hdr.empty() ? 0u : hdr[sorted.offsets()[p] + k];
              out.texels[p * size_t(layers) + k] = {w, fragments[k].rgba, extra};
              r.first = std::max(r.first, w);
              r.second = std::min(r.second, w);
            }
          }
        return r;
      },
      [](Range a, Range b) {
        return Range{std::max(a.first, b.first), std::min(a.second, b.second)};
      });
  out.nearestW = range.first;
  out.farthestW = out.nearestW > 0.0f ? range.second : 0.0f;
  return out;
}

}  // namespace deepimage::dof
