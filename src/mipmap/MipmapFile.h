#pragma once
// A deep mipmap as a file (docs/MIPMAP.md): every level, 0 (the input) to 1x1, one part of a
// multi-part deep OpenEXR file each (part i is level i), each a geometry capture of its own
// with its normals and its level's camera, so `flatten --level` and `reproject --level` read
// a level as they read any capture. Beside the deep mipmap, the two baselines of thesis 7.6
// in the same form: discarding pixels and the regular mipmap of the composited image.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "deepimage/Camera.h"
#include "deepimage/DeepImage.h"
#include "mipmap/DeepMipmap.h"

namespace deepimage::mipmap {

// TwoD, ThreeD: the deep mipmap (MipmapOptions::mode). Discard: each tile's top-left pixel
// kept, fragments and normals as they are. Regular: the image composited, then box-filtered
// 2x2 (RegularMipmap.h); a level pixel is one fragment at the nearest depth of its tile's
// pixels, and has no normal (the regular mipmap throws the geometry away).
enum class MipmapMethod { TwoD, ThreeD, Discard, Regular };
// "2d", "3d", "discard", "regular": the file's deepimage:mipmap tag.
std::string_view mipmapMethodName(MipmapMethod method);

struct MipmapFileLevel {
  DeepImage image;                // sorted
  std::vector<uint32_t> normals;  // eye space, octahedral, beside the fragments; or empty
  std::optional<Camera> camera;   // the level's capture camera (halfCamera's pixels)
};

// The capture camera of a level of width x height made from one of twice the size: the same
// eye and orientation, the field (or height) grown by halfCamera's half pixel on odd sides.
Camera halfLevelCamera(const Camera& below, int belowWidth, int belowHeight);

// Every level, 0 to 1x1, by `method`; level 0 is the input as given. TwoD, ThreeD and Discard
// need the normals and the camera; Regular takes any deep image (camera optional). The deep
// mipmap's options other than mode are options'; mode comes from method.
std::vector<MipmapFileLevel> mipmapFileLevels(const DeepImage& input,
                                              std::span<const uint32_t> normals,
                                              const std::optional<Camera>& camera,
                                              MipmapMethod method, MipmapOptions options = {});

// Writes the levels as one multi-part deep OpenEXR file, part i level i, named "level<i>" and
// tagged with the level and method. Atomic: the file appears whole or not at all.
void writeMipmapExr(const std::filesystem::path& path, std::span<const MipmapFileLevel> levels,
                    MipmapMethod method);

}  // namespace deepimage::mipmap
