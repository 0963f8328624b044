#pragma once
// Deep image mipmapping (thesis 7.6): half-resolution deep images built recursively from the
// separate 2x2 tiles of the level below, down to 1x1. In each tile the sweep's connected
// groups (TileSweep.h; silhouette groups ignored) average into new fragments, which a fixed
// array per pixel merges on overflow and where closer than eq 7.7 (FragmentMerge.h). Every
// level is itself a sorted GeometricDeepImage with its own camera, so the raycaster, the
// compositor and `deepimage compare` read it like any capture. See docs/MIPMAP.md.
#include <cstdint>
#include <glm/glm.hpp>
#include <string_view>
#include <vector>

#include "deepimage/DeepImage.h"
#include "mipmap/FragmentMerge.h"
#include "sampling/Connect.h"
#include "sampling/FragmentGeometry.h"

namespace deepimage::mipmap {

struct MipmapOptions {
  SamplingMode mode = SamplingMode::TwoD;
  sampling::ConnectParams connect;  // the half-vector function, c = 0.2 (thesis 7.4)
  int maxFragments = 16;            // per pixel of every level above 0 (1 to 16)
  float closeFactor = 1.0f;         // eq 7.7: merge fragments closer than this many pixels
  float minNz = 0.125f;             // eq 7.14's bound on |n_z| (surface area at most 8x)
  int threads = 0;                  // 0: every TBB thread; rows of tiles run in parallel
};

// "2d", "3d"; parse throws Error naming both for anything else.
std::string_view samplingModeName(SamplingMode mode);
SamplingMode parseSamplingMode(std::string_view name);

// One level above 0. Its fragments are sorted front to back in every pixel; colour and
// weight are parallel to image.fragments(), as geometry is.
struct MipmapLevel {
  int level = 0;  // 1: half the input's size
  DeepImage image;
  std::vector<sampling::FragmentGeometry> geometry;
  sampling::CaptureCamera camera;
  // Straight linear RGBA at full precision, as written (in 2D alpha already carries the
  // coverage): what the next level reads, where the fragments carry it rounded to RGBA8.
  std::vector<glm::vec4> colour;
  std::vector<uint32_t> weight;  // the level-0 fragments each fragment stands for

  sampling::GeometricDeepImage view() const { return {image, geometry, camera}; }
};

// The capture's camera for the level above: half the pixels (rounded up), each twice as
// wide. An odd side grows by half a pixel of the level below, which the centred capture
// camera cannot place: such a level sits within half a pixel of where it covers.
sampling::CaptureCamera halfCamera(const sampling::CaptureCamera& camera);

// The level above `source`: `level` is the new level's number, colour and weight the
// source's (null for a capture: its RGBA8 colour and a weight of one per fragment).
MipmapLevel buildLevel(const sampling::GeometricDeepImage& source, const glm::vec4* colour,
                       const uint32_t* weight, int level, const MipmapOptions& options);

struct DeepMipmap {
  SamplingMode mode = SamplingMode::TwoD;
  std::vector<MipmapLevel> levels;  // levels[i] is level i + 1; level 0 is the input

  const MipmapLevel& level(int n) const { return levels.at(size_t(n - 1)); }
  int topLevel() const { return int(levels.size()); }
};

// Every level from the sorted input (sortPixels() called) up to 1x1. Deterministic: the same
// levels whatever the thread count.
DeepMipmap buildDeepMipmap(const sampling::GeometricDeepImage& input, const MipmapOptions& options);

}  // namespace deepimage::mipmap
