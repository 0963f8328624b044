#include "mipmap/DeepMipmap.h"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "deepimage/Error.h"
#include "sampling/TileSweep.h"

namespace deepimage::mipmap {
namespace {

using sampling::CaptureCamera;
using sampling::FragmentGeometry;
using sampling::FragmentGroup;
using sampling::GeometricDeepImage;

struct Source {
  const GeometricDeepImage& deep;
  const glm::vec4* colour;
  const uint32_t* weight;
  const glm::vec3* normals;  // each fragment's normal, decoded once for the level

  glm::vec4 colourOf(uint64_t f) const {
    return colour ? colour[f] : unpackSrgb8Alpha8(deep.image.fragments()[f].rgba);
  }
  uint32_t weightOf(uint64_t f) const { return weight ? weight[f] : 1u; }
};

// A connected group summed and averaged into one fragment, as if traced down the tile's
// centre: depth and normal the members' mean. 2D: premultiplied colour, the mean over the
// group's mask. 3D: RGB weighted by alpha x surface area (eq 7.11, 7.13; one slot each), alpha
// the members' mean (they are samples of one surface, not layers).
MergeFragment averageGroup(const Source& s, const FragmentGroup& g, SamplingMode mode,
                           float minNz) {
  MergeFragment c;
  glm::vec3 normalSum(0.0f), weightedRgb(0.0f);
  glm::vec4 sum(0.0f);
  float depthSum = 0.0f, areaWeight = 0.0f;
  for (int m = 0; m < g.size; ++m) {
    const uint64_t f = g.fragment[m];
    const glm::vec4 col = s.colourOf(f);
    const glm::vec3 n = s.normals[f];
    c.mask = uint8_t(c.mask | (1u << g.slot[m]));
    c.weight += s.weightOf(f);
    depthSum += s.deep.image.fragments()[f].depth;
    normalSum += n;
    if (mode == SamplingMode::TwoD) {
      sum += glm::vec4(glm::vec3(col) * col.a, col.a);
    } else {
      const float w = col.a / std::max(std::abs(n.z), minNz);
      weightedRgb += w * glm::vec3(col);
      areaWeight += w;
      sum += col;
    }
  }
  const float k = float(g.size);
  c.depth = depthSum / k;
  const float len = glm::length(normalSum);
  c.normal = len > 1e-6f ? normalSum / len : s.normals[g.fragment[0]];
  if (mode == SamplingMode::TwoD)
    c.colour = sum / k;
  else
    c.colour =
        glm::vec4(areaWeight > 0.0f ? weightedRgb / areaWeight : glm::vec3(sum) / k, sum.a / k);
  return c;
}

// The colour a level stores: straight linear RGBA; in 2D the coverage scales alpha (thesis 7.6:
// "scaling all fragments' alpha values by |m| / 4").
glm::vec4 writtenColour(const MergeFragment& f, SamplingMode mode) {
  if (mode == SamplingMode::ThreeD) return glm::clamp(f.colour, 0.0f, 1.0f);
  const float a = f.colour.a;
  const glm::vec3 rgb = a > 0.0f ? glm::vec3(f.colour) / a : glm::vec3(0.0f);
  return glm::clamp(glm::vec4(rgb, a * float(f.coverage()) * 0.25f), 0.0f, 1.0f);
}

struct RowOutput {
  std::vector<Fragment> fragments;
  std::vector<FragmentGeometry> geometry;
  std::vector<glm::vec4> colour;
  std::vector<uint32_t> weight;
  std::vector<uint32_t> counts;       // per pixel of the row
  std::vector<FragmentGroup> groups;  // one tile's, from the sweep

  void clear() {
    fragments.clear();
    geometry.clear();
    colour.clear();
    weight.clear();
    counts.clear();
  }
};

// What one level's build works in, kept from level to level so that
// each level does not fault in fresh pages: the source's positions and normals, decoded once
// for the sweep and the averaging, and each row of tiles' output before the rows are joined.
struct LevelScratch {
  std::vector<glm::vec3> positions;
  std::vector<glm::vec3> normals;
  std::vector<RowOutput> rows;
};

MipmapLevel buildLevelWith(LevelScratch& scratch, const GeometricDeepImage& source,
                           const glm::vec4* colour, const uint32_t* weight, int level,
                           const MipmapOptions& options);

}  // namespace

std::string_view samplingModeName(SamplingMode mode) {
  return mode == SamplingMode::TwoD ? "2d" : "3d";
}

SamplingMode parseSamplingMode(std::string_view name) {
  if (name == "2d") return SamplingMode::TwoD;
  if (name == "3d") return SamplingMode::ThreeD;
  throw Error("unknown sampling mode '" + std::string(name) + "' (known: 2d, 3d)");
}

CaptureCamera halfCamera(const CaptureCamera& camera) {
  CaptureCamera c = camera;
  c.width = (camera.width + 1) / 2;
  c.height = (camera.height + 1) / 2;
  const float grow = float(2 * c.height) / float(camera.height);  // 1 for an even height
  if (camera.projection == Projection::Orthographic) {
    c.orthoHeight = camera.orthoHeight * grow;
  } else {
    const float t = std::tan(glm::radians(camera.fovYDegrees) * 0.5f) * grow;
    c.fovYDegrees = glm::degrees(2.0f * std::atan(t));
  }
  return c;
}

MipmapLevel buildLevel(const GeometricDeepImage& source, const glm::vec4* colour,
                       const uint32_t* weight, int level, const MipmapOptions& options) {
  LevelScratch scratch;
  return buildLevelWith(scratch, source, colour, weight, level, options);
}

namespace {

MipmapLevel buildLevelWith(LevelScratch& scratch, const GeometricDeepImage& source,
                           const glm::vec4* colour, const uint32_t* weight, int level,
                           const MipmapOptions& options) {
  // Each fragment meets one tile: its position and normal worked out once, rows in parallel.
  const DeepImage& image = source.image;
  scratch.positions.resize(image.fragmentCount());
  scratch.normals.resize(image.fragmentCount());
  tbb::parallel_for(0, image.height(), [&](int y) {
    for (int x = 0; x < image.width(); ++x) {
      const size_t p = size_t(y) * size_t(image.width()) + size_t(x);
      for (uint64_t f = image.offsets()[p]; f < image.offsets()[p + 1]; ++f) {
        scratch.positions[f] = source.position(f, x, y);
        scratch.normals[f] = source.normal(f);
      }
    }
  });
  const Source src{source, colour, weight, scratch.normals.data()};
  MipmapLevel out;
  out.level = level;
  out.camera = halfCamera(source.camera);
  const int w = (source.image.width() + 1) / 2, h = (source.image.height() + 1) / 2;

  PixelMergeRules rules;
  rules.mode = options.mode;
  rules.capacity = options.maxFragments;
  if (out.camera.projection == Projection::Orthographic)
    rules.pixelSize = out.camera.pixelSize(0.0f);
  else
    rules.pixelSize = 0.0f, rules.pixelSizePerDepth = out.camera.pixelSize(1.0f);
  rules.closeFactor = options.closeFactor;
  rules.fullWeight = std::ldexp(1.0f, 2 * level);
  rules.minNz = options.minNz;

  if (scratch.rows.size() < size_t(h)) scratch.rows.resize(size_t(h));
  std::vector<RowOutput>& rows = scratch.rows;
  tbb::parallel_for(0, h, [&](int ty) {
    RowOutput& row = rows[size_t(ty)];
    row.clear();
    PixelFragments pixel(rules);
    for (int tx = 0; tx < w; ++tx) {
      // The tile's groups (the 2x2 sweep, separate tiles), then straight into its pixel.
      row.groups.clear();
      sampling::sweepTile(source, scratch.positions.data(), scratch.normals.data(), 2 * tx, 2 * ty,
                          options.connect, row.groups);
      pixel.clear();
      for (const FragmentGroup& g : row.groups) {
        // Silhouettes are kept by their front and back surfaces; in 3D a lone fragment would
        // widen silhouettes and is dropped.
        if (g.kind == FragmentGroup::Kind::Silhouette) continue;
        if (options.mode == SamplingMode::ThreeD && g.size == 1) continue;
        pixel.add(averageGroup(src, g, options.mode, options.minNz));
      }
      pixel.mergeClose();
      // Written in the total order of Fragment::key (depth, then the RGBA8 word).
      const size_t first = row.fragments.size();
      for (int i = 0; i < pixel.size(); ++i) {
        const glm::vec4 c = writtenColour(pixel[i], options.mode);
        row.fragments.push_back({packSrgb8Alpha8(c), pixel[i].depth});
        row.geometry.push_back({sampling::encodeOctahedral(pixel[i].normal)});
        row.colour.push_back(c);
        row.weight.push_back(pixel[i].weight);
      }
      const size_t n = row.fragments.size() - first;
      bool sorted = true;
      for (size_t i = first + 1; i < first + n && sorted; ++i)
        sorted = row.fragments[i - 1].key() < row.fragments[i].key();
      if (!sorted) {
        uint32_t order[PixelFragments::kMaxCapacity];
        std::iota(order, order + n, 0u);
        const Fragment* f = row.fragments.data() + first;
        // In depth order but for ties: an insertion sort (std::stable_sort would allocate).
        for (size_t i = 1; i < n; ++i)
          for (size_t j = i; j > 0 && f[order[j]].key() < f[order[j - 1]].key(); --j)
            std::swap(order[j], order[j - 1]);
        auto permute = [&](auto& v) {
          using T = typename std::decay_t<decltype(v)>::value_type;
          T tmp[PixelFragments::kMaxCapacity];
          for (size_t i = 0; i < n; ++i) tmp[i] = v[first + order[i]];
          std::copy(tmp, tmp + n, v.begin() + std::ptrdiff_t(first));
        };
        permute(row.fragments);
        permute(row.geometry);
        permute(row.colour);
        permute(row.weight);
      }
      row.counts.push_back(uint32_t(n));
    }
  });

  std::vector<uint64_t> offsets{0};
  offsets.reserve(size_t(w) * size_t(h) + 1);
  size_t total = 0;
  for (int ty = 0; ty < h; ++ty) total += rows[size_t(ty)].fragments.size();
  std::vector<Fragment> fragments;
  fragments.reserve(total);
  out.geometry.reserve(total);
  out.colour.reserve(total);
  out.weight.reserve(total);
  for (int ty = 0; ty < h; ++ty) {
    const RowOutput& row = rows[size_t(ty)];
    for (uint32_t n : row.counts) offsets.push_back(offsets.back() + n);
    fragments.insert(fragments.end(), row.fragments.begin(), row.fragments.end());
    out.geometry.insert(out.geometry.end(), row.geometry.begin(), row.geometry.end());
    out.colour.insert(out.colour.end(), row.colour.begin(), row.colour.end());
    out.weight.insert(out.weight.end(), row.weight.begin(), row.weight.end());
  }
  out.image = DeepImage(w, h, std::move(offsets), std::move(fragments));
  return out;
}

}  // namespace

DeepMipmap buildDeepMipmap(const GeometricDeepImage& input, const MipmapOptions& options) {
  if (options.maxFragments < 1 || options.maxFragments > PixelFragments::kMaxCapacity)
    throw Error("deep mipmap: fragments per pixel must be 1 to " +
                std::to_string(PixelFragments::kMaxCapacity) + ", not " +
                std::to_string(options.maxFragments));
  if (input.image.width() < 1 || input.image.height() < 1)
    throw Error("deep mipmap: the input image is empty");
  if (input.geometry.size() != input.image.fragmentCount())
    throw Error("deep mipmap: the geometry does not match the fragments");
  if (input.camera.width != input.image.width() || input.camera.height != input.image.height())
    throw Error("deep mipmap: the capture camera is not the image's size");
  DeepMipmap mip;
  mip.mode = options.mode;
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
  LevelScratch scratch;
  arena.execute([&] {
    int w = input.image.width(), h = input.image.height();
    for (int level = 1; w > 1 || h > 1; ++level) {
      if (mip.levels.empty())
        mip.levels.push_back(buildLevelWith(scratch, input, nullptr, nullptr, level, options));
      else {
        MipmapLevel next =
            buildLevelWith(scratch, mip.levels.back().view(), mip.levels.back().colour.data(),
                           mip.levels.back().weight.data(), level, options);
        mip.levels.push_back(std::move(next));
      }
      w = (w + 1) / 2;
      h = (h + 1) / 2;
    }
  });
  return mip;
}

}  // namespace deepimage::mipmap
