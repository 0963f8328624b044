#include "dof/HfrPyramid.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "deepimage/DofHdr.h"
#include "deepimage/Error.h"
#include "deepimage/Fragment.h"

namespace deepimage::dof {
namespace {

// A cell's discs while it is built: sorted by depth, merged by least sigma when over capacity.
class MergeList {
 public:
  MergeList(int capacity, float cocThreshold)
      : mCapacity(capacity), mInvT2(1.0f / (cocThreshold * cocThreshold)) {}
  void clear() { mCount = 0; }

  void insert(const WorkDisc& d) {
    // Sorted insertion; equal depths keep arrival order, so the result never depends on timing.
    int i = mCount;
    while (i > 0 && mDiscs[size_t(i - 1)].depth > d.depth) {
      mDiscs[size_t(i)] = mDiscs[size_t(i - 1)];
      --i;
    }
    mDiscs[size_t(i)] = d;
    if (++mCount > mCapacity) mergeClosestPair();
  }
  int count() const { return mCount; }
  const WorkDisc& operator[](int i) const { return mDiscs[size_t(i)]; }

 private:
  // Eq 8.8-8.10, among adjacent pairs only (discs close in depth are the likely candidates).
  float sigma(const WorkDisc& a, const WorkDisc& b) const {
    const glm::vec4 dc = a.rgba - b.rgba;
    const glm::vec2 dp = a.pos - b.pos;
    const float du = a.depth - b.depth;
    return glm::dot(dc, dc) + du * du + glm::dot(dp, dp) * mInvT2 + (a.weight + b.weight) * mInvT2;
  }
  void mergeClosestPair() {
    int best = 0;
    float bestSigma = sigma(mDiscs[0], mDiscs[1]);
    for (int i = 1; i + 1 < mCount; ++i) {
      const float s = sigma(mDiscs[size_t(i)], mDiscs[size_t(i + 1)]);
      if (s < bestSigma) bestSigma = s, best = i;
    }
    // Eq 8.11: every attribute averaged by weight, the weights summed. Colour is averaged as
    // premultiplied (by weight times alpha), so a cut-out's transparent black does not darken.
    WorkDisc& a = mDiscs[size_t(best)];
    const WorkDisc& b = mDiscs[size_t(best + 1)];
    const float w = a.weight + b.weight;
    const float ta = a.weight / w, tb = b.weight / w;
    const float ca = a.weight * a.rgba.a, cb = b.weight * b.rgba.a;
    const glm::vec3 rgb = ca + cb > 0.0f
                              ? (ca * glm::vec3(a.rgba) + cb * glm::vec3(b.rgba)) / (ca + cb)
                              : ta * glm::vec3(a.rgba) + tb * glm::vec3(b.rgba);
    a.depth = ta * a.depth + tb * b.depth;
    a.rgba = glm::vec4(rgb, ta * a.rgba.a + tb * b.rgba.a);
    a.pos = ta * a.pos + tb * b.pos;
    a.weight = w;
    for (int i = best + 1; i + 1 < mCount; ++i) mDiscs[size_t(i)] = mDiscs[size_t(i + 1)];
    --mCount;
  }

  int mCapacity;
  float mInvT2;
  int mCount = 0;
  std::array<WorkDisc, 256> mDiscs;
};

HfrLevel makeLevel(int level, int imageWidth, int imageHeight, int capacity) {
  HfrLevel out;
  out.level = level;
  out.width = std::max(1, (imageWidth + (1 << level) - 1) >> level);
  out.height = std::max(1, (imageHeight + (1 << level) - 1) >> level);
  out.capacity = capacity;
  out.discs.resize(size_t(out.width) * size_t(out.height) * size_t(capacity));
  out.counts.assign(size_t(out.width) * size_t(out.height), 0);
  return out;
}

void store(HfrLevel& level, int x, int y, const MergeList& list) {
  const float side = level.cellSide();
  const glm::vec2 origin(float(x) * side, float(y) * side);
  Disc* out = level.discs.data() + level.cell(x, y) * size_t(level.capacity);
  for (int i = 0; i < list.count(); ++i) out[i] = pack(list[i], origin, side);
  level.counts[level.cell(x, y)] = uint8_t(list.count());
}

HfrLevel buildCentre(const DeepImage& image, const HfrOptions& options) {
  HfrLevel level = makeLevel(0, image.width(), image.height(), options.centreDiscs);
  const int w = image.width();
  tbb::parallel_for(0, image.height(), [&](int y) {
    MergeList list(level.capacity, 1.0f);  // once a row: its array is large
    for (int x = 0; x < w; ++x) {
      list.clear();
      float previous = -INFINITY;
      const size_t pixel = size_t(y) * size_t(w) + size_t(x);
      const uint64_t first = image.offsets()[pixel];
      for (const Fragment& f : image.pixel(pixel)) {
        if (f.depth < previous) throw Error("depth of field needs a sorted deep image");
        previous = f.depth;
        glm::vec4 colour = unpackSrgb8Alpha8(f.rgba);
        if (!options.hdr.empty())
          colour += glm::vec4(
              unpackRgb9e5(options.hdr[first + size_t(&f - image.pixel(pixel).data())]), 0.0f);
        list.insert({f.depth, colour, {float(x) + 0.5f, float(y) + 0.5f}, 1.0f});
      }
      store(level, x, y, list);
    }
  });
  return level;
}

// Level l + 1 of one pyramid from level l: the 2x2 child cells' discs of radius >= 2^l on this
// pyramid's side of the focus plane (sign -1 foreground, +1 background).
HfrLevel buildAbove(const HfrLevel& below, const ThinLens& lens, float sign, int imageWidth,
                    int imageHeight, const HfrOptions& options) {
  HfrLevel level = makeLevel(below.level + 1, imageWidth, imageHeight, options.discsPerCell);
  const float threshold = below.cellSide();
  const float childSide = below.cellSide();
  tbb::parallel_for(0, level.height, [&](int y) {
    MergeList list(level.capacity, level.cellSide());
    for (int x = 0; x < level.width; ++x) {
      list.clear();
      for (int cy = 2 * y; cy < std::min(2 * y + 2, below.height); ++cy)
        for (int cx = 2 * x; cx < std::min(2 * x + 2, below.width); ++cx) {
          const Disc* discs = below.list(cx, cy);
          const glm::vec2 origin(float(cx) * childSide, float(cy) * childSide);
          for (int i = 0; i < below.counts[below.cell(cx, cy)]; ++i)
            if (sign * lens.cocRadius(discs[i].depth) >= threshold)
              list.insert(unpack(discs[i], origin, childSide));
        }
      store(level, x, y, list);
    }
  });
  return level;
}

bool empty(const HfrLevel& level) {
  return std::all_of(level.counts.begin(), level.counts.end(), [](uint8_t c) { return c == 0; });
}

// Drops the discs a level does not composite (radius >= 2 cells): the levels above hold them.
void truncate(HfrLevel& level, const ThinLens& lens) {
  const float limit = 2.0f * level.cellSide();
  tbb::parallel_for(size_t(0), level.counts.size(), [&](size_t c) {
    Disc* discs = level.discs.data() + c * size_t(level.capacity);
    int kept = 0;
    for (int i = 0; i < level.counts[c]; ++i)
      if (std::abs(lens.cocRadius(discs[i].depth)) < limit) discs[kept++] = discs[i];
    level.counts[c] = uint8_t(kept);
  });
}

}  // namespace

HfrPyramids buildHfrPyramids(const DeepImage& image, const ThinLens& lens,
                             const HfrOptions& options) {
  if (options.centreDiscs < 1 || options.discsPerCell < 1 || options.centreDiscs > 255 ||
      options.discsPerCell > 255)
    throw Error("HFR: discs per cell must be between 1 and 255");
  HfrPyramids out;
  out.centre = buildCentre(image, options);
  const int top = int(std::ceil(std::log2(double(std::max({image.width(), image.height(), 1})))));
  for (float sign : {-1.0f, 1.0f}) {
    std::vector<HfrLevel>& pyramid = sign < 0.0f ? out.foreground : out.background;
    for (int l = 1; l <= top; ++l) {
      const HfrLevel& below = l == 1 ? out.centre : pyramid.back();
      HfrLevel level = buildAbove(below, lens, sign, image.width(), image.height(), options);
      if (empty(level)) break;  // nothing larger remains: the levels above would be empty too
      pyramid.push_back(std::move(level));
    }
  }
  // Each level keeps what it composites; a pyramid's top level keeps everything it has.
  if (top > 0) truncate(out.centre, lens);
  for (std::vector<HfrLevel>* pyramid : {&out.foreground, &out.background})
    for (size_t i = 0; i + 1 < pyramid->size(); ++i) truncate((*pyramid)[i], lens);
  return out;
}

}  // namespace deepimage::dof
