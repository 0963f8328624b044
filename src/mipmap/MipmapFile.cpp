#include "mipmap/MipmapFile.h"

#include <algorithm>
#include <limits>
#include <string>

#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"
#include "mipmap/RegularMipmap.h"

namespace deepimage::mipmap {
namespace {

using sampling::CaptureCamera;
using sampling::FragmentGeometry;

// Each tile's top-left pixel, its fragments and normals as they are.
MipmapFileLevel discardHalf(const MipmapFileLevel& below) {
  const DeepImage& in = below.image;
  const int w = (in.width() + 1) / 2, h = (in.height() + 1) / 2;
  MipmapFileLevel out;
  std::vector<uint64_t> offsets{0};
  std::vector<Fragment> fragments;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t p = size_t(2 * y) * size_t(in.width()) + size_t(2 * x);
      const auto px = in.pixel(p);
      fragments.insert(fragments.end(), px.begin(), px.end());
      out.normals.insert(out.normals.end(), below.normals.begin() + ptrdiff_t(in.offsets()[p]),
                         below.normals.begin() + ptrdiff_t(in.offsets()[p + 1]));
      offsets.push_back(fragments.size());
    }
  out.image = DeepImage(w, h, std::move(offsets), std::move(fragments));
  return out;
}

// The nearest fragment's depth in each pixel (infinity where empty), and its 2x2 minimum.
std::vector<float> frontDepths(const DeepImage& image) {
  std::vector<float> d(image.pixelCount(), std::numeric_limits<float>::infinity());
  for (size_t p = 0; p < d.size(); ++p)
    for (const Fragment& f : image.pixel(p)) d[p] = std::min(d[p], f.depth);
  return d;
}
std::vector<float> minHalf(const std::vector<float>& d, int width, int height) {
  const int w = (width + 1) / 2, h = (height + 1) / 2;
  std::vector<float> out(size_t(w) * size_t(h), std::numeric_limits<float>::infinity());
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      float& o = out[size_t(y / 2) * size_t(w) + size_t(x / 2)];
      o = std::min(o, d[size_t(y) * size_t(width) + size_t(x)]);
    }
  return out;
}

// A flat premultiplied level as a deep image: one fragment per pixel with any alpha.
DeepImage flatAsDeep(const Image& flat, const std::vector<float>& depth) {
  std::vector<uint64_t> offsets{0};
  std::vector<Fragment> fragments;
  for (size_t p = 0; p < flat.pixels.size(); ++p) {
    const glm::vec4 c = flat.pixels[p];
    if (c.a > 0.0f)
      fragments.push_back(
          {packSrgb8Alpha8(glm::clamp(glm::vec4(glm::vec3(c) / c.a, c.a), 0.0f, 1.0f)), depth[p]});
    offsets.push_back(fragments.size());
  }
  return DeepImage(flat.width, flat.height, std::move(offsets), std::move(fragments));
}

}  // namespace

std::string_view mipmapMethodName(MipmapMethod method) {
  switch (method) {
    case MipmapMethod::TwoD: return "2d";
    case MipmapMethod::ThreeD: return "3d";
    case MipmapMethod::Discard: return "discard";
    case MipmapMethod::Regular: return "regular";
  }
  return "?";
}

Camera halfLevelCamera(const Camera& below, int belowWidth, int belowHeight) {
  const CaptureCamera half = halfCamera(CaptureCamera::from(below, belowWidth, belowHeight));
  Camera c = below;
  c.fovYDegrees = half.fovYDegrees;
  c.orthoHeight = half.orthoHeight;
  return c;
}

std::vector<MipmapFileLevel> mipmapFileLevels(const DeepImage& input,
                                              std::span<const uint32_t> normals,
                                              const std::optional<Camera>& camera,
                                              MipmapMethod method, MipmapOptions options) {
  const bool needsGeometry = method != MipmapMethod::Regular;
  if (needsGeometry && (!camera || normals.size() != input.fragmentCount()))
    throw Error(std::string("a ") + std::string(mipmapMethodName(method)) +
                " mipmap needs each fragment's normal and the capture camera");
  std::vector<MipmapFileLevel> levels;
  MipmapFileLevel& base = levels.emplace_back();
  base.image = input;
  base.normals.assign(normals.begin(), normals.end());
  if (base.normals.empty())
    base.image.sortPixels();
  else
    base.image.sortPixels(std::span<uint32_t>(base.normals));
  base.camera = camera;
  // Each level's camera from the one below.
  const auto cameraAbove = [&](const MipmapFileLevel& below) -> std::optional<Camera> {
    if (!below.camera) return std::nullopt;
    return halfLevelCamera(*below.camera, below.image.width(), below.image.height());
  };

  if (method == MipmapMethod::TwoD || method == MipmapMethod::ThreeD) {
    options.mode = method == MipmapMethod::TwoD ? SamplingMode::TwoD : SamplingMode::ThreeD;
    static_assert(sizeof(FragmentGeometry) == sizeof(uint32_t));
    const std::span<const FragmentGeometry> geometry(
        reinterpret_cast<const FragmentGeometry*>(levels[0].normals.data()),
        levels[0].normals.size());
    DeepMipmap mip = buildDeepMipmap(
        {levels[0].image, geometry,
         CaptureCamera::from(*camera, levels[0].image.width(), levels[0].image.height())},
        options);
    for (MipmapLevel& l : mip.levels) {
      MipmapFileLevel next;
      next.camera = cameraAbove(levels.back());
      next.image = std::move(l.image);
      next.normals.resize(l.geometry.size());
      for (size_t i = 0; i < l.geometry.size(); ++i) next.normals[i] = l.geometry[i].normal;
      levels.push_back(std::move(next));
    }
    return levels;
  }
  if (method == MipmapMethod::Discard) {
    while (levels.back().image.width() > 1 || levels.back().image.height() > 1) {
      MipmapFileLevel next = discardHalf(levels.back());
      next.camera = cameraAbove(levels.back());
      levels.push_back(std::move(next));
    }
    return levels;
  }
  // Regular: levels of the composited image, each pixel one fragment at its tile's front.
  const std::vector<Image> flat = regularMipmap(compositeSorted(levels[0].image));
  std::vector<float> depth = frontDepths(levels[0].image);
  for (const Image& f : flat) {
    const MipmapFileLevel& below = levels.back();
    depth = minHalf(depth, below.image.width(), below.image.height());
    MipmapFileLevel next;
    next.camera = cameraAbove(below);
    next.image = flatAsDeep(f, depth);
    levels.push_back(std::move(next));
  }
  return levels;
}

void writeMipmapExr(const std::filesystem::path& path, std::span<const MipmapFileLevel> levels,
                    MipmapMethod method) {
  std::vector<DeepExrPart> parts(levels.size());
  for (size_t i = 0; i < levels.size(); ++i) {
    parts[i].name = "level" + std::to_string(i);
    parts[i].image = &levels[i].image;
    parts[i].geometry.normals = levels[i].normals;
    parts[i].geometry.camera = levels[i].camera ? &*levels[i].camera : nullptr;
    parts[i].mipmapLevel = int(i);
    parts[i].mipmapMethod = std::string(mipmapMethodName(method));
  }
  writeDeepExrParts(path, parts);
}

}  // namespace deepimage::mipmap
