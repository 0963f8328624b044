#include "sampling/GeometryCapture.h"

namespace deepimage::sampling {

void sortWithGeometry(DeepImage& image, std::vector<uint32_t>& normals) {
  image.sortPixels(std::span<uint32_t>(normals));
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
