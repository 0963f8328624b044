#include "sampling/GeometryCapture.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <numeric>

#include "deepimage/Error.h"

namespace deepimage::sampling {

void sortWithGeometry(DeepImage& image, std::vector<uint32_t>& normals) {
  if (normals.size() != image.fragmentCount())
    throw Error("sortWithGeometry: " + std::to_string(normals.size()) + " normals for " +
                std::to_string(image.fragmentCount()) + " fragments");
  tbb::parallel_for(tbb::blocked_range<size_t>(0, image.pixelCount(), 1024), [&](auto r) {
    std::vector<uint32_t> order;
    std::vector<Fragment> fragments;
    std::vector<uint32_t> sortedNormals;
    for (size_t p = r.begin(); p != r.end(); ++p) {
      const std::span<Fragment> list = image.pixel(p);
      if (list.size() < 2) continue;
      uint32_t* n = normals.data() + image.offsets()[p];
      order.resize(list.size());
      std::iota(order.begin(), order.end(), 0u);
      std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        const uint64_t ka = list[a].key(), kb = list[b].key();
        return ka != kb ? ka < kb : n[a] < n[b];
      });
      fragments.assign(list.begin(), list.end());
      sortedNormals.assign(n, n + list.size());
      for (size_t i = 0; i < order.size(); ++i) {
        list[i] = fragments[order[i]];
        n[i] = sortedNormals[order[i]];
      }
    }
  });
}

GeometricCapture geometricCapture(const Lfb& lfb, const Camera& camera) {
  std::vector<uint32_t> normals;
  GeometricCapture c{
      lfb.toDeepImage(normals), {}, CaptureCamera::from(camera, lfb.width(), lfb.height()), camera};
  sortWithGeometry(c.image, normals);
  c.geometry.resize(normals.size());
  for (size_t i = 0; i < normals.size(); ++i) c.geometry[i].normal = normals[i];
  return c;
}

GeometricCapture captureGeometry(const Scene& scene, const View& view, LfbLayout layout,
                                 const RasterOptions& raster, const LfbOptions& lfbOptions) {
  const std::unique_ptr<Lfb> lfb = makeLfb(layout, lfbOptions);
  lfb->setGeometryCapture(true);
  captureLfb(*lfb, scene, view, raster);
  return geometricCapture(*lfb, view.camera);
}

}  // namespace deepimage::sampling
