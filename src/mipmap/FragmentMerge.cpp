#include "mipmap/FragmentMerge.h"

#include <algorithm>
#include <cmath>

namespace deepimage::mipmap {

float surfaceArea(const MergeFragment& f, float minNz) {
  return float(f.coverage()) / std::max(std::abs(f.normal.z), minNz);
}

MergeFragment mergePair(SamplingMode mode, const MergeFragment& front, const MergeFragment& back,
                        float minNz) {
  MergeFragment c;
  c.mask = uint8_t(front.mask | back.mask);
  if (mode == SamplingMode::TwoD) {
    const float onlyFront = float(std::popcount(unsigned(front.mask & ~back.mask)));
    const float onlyBack = float(std::popcount(unsigned(back.mask & ~front.mask)));
    const float both = float(std::popcount(unsigned(front.mask & back.mask)));
    const glm::vec4 over = front.colour + (1.0f - front.colour.a) * back.colour;
    c.colour =
        (front.colour * onlyFront + back.colour * onlyBack + over * both) / float(c.coverage());
  } else {
    const float wf = front.colour.a * surfaceArea(front, minNz);
    const float wb = back.colour.a * surfaceArea(back, minNz);
    const glm::vec3 rgb =
        wf + wb > 0.0f ? (wf * glm::vec3(front.colour) + wb * glm::vec3(back.colour)) / (wf + wb)
                       : 0.5f * (glm::vec3(front.colour) + glm::vec3(back.colour));
    // Eq 7.12 where both cover the tile; where one does alone, its own alpha (else two halves
    // of one surface, split by the sweep, would merge into a more opaque one).
    const float onlyFront = float(std::popcount(unsigned(front.mask & ~back.mask)));
    const float onlyBack = float(std::popcount(unsigned(back.mask & ~front.mask)));
    const float both = float(std::popcount(unsigned(front.mask & back.mask)));
    const float through = 1.0f - (1.0f - front.colour.a) * (1.0f - back.colour.a);
    c.colour =
        glm::vec4(rgb, (front.colour.a * onlyFront + back.colour.a * onlyBack + through * both) /
                           float(c.coverage()));
  }
  const float wf = float(std::max(front.weight, 1u)), wb = float(std::max(back.weight, 1u));
  c.depth = (wf * front.depth + wb * back.depth) / (wf + wb);
  // The two sides of a thin wall (a bottle's outer and inner glass) face opposite ways: their
  // sum would cancel to a normal in no direction, which then connects to anything. Their
  // merge is one sheet, its normal the front's side of the sheet.
  const glm::vec3 backNormal =
      glm::dot(front.normal, back.normal) < 0.0f ? -back.normal : back.normal;
  const glm::vec3 n = wf * front.normal + wb * backNormal;
  const float len = glm::length(n);
  c.normal = len > 1e-6f ? n / len : front.normal;
  c.weight = front.weight + back.weight;
  return c;
}

float PixelFragments::mergeCost(int i, float visibility) const {
  const MergeFragment& a = mFragments[i];
  const MergeFragment& b = mFragments[i + 1];
  const float gap = (b.depth - a.depth) / mRules.pixelAt(0.5f * (a.depth + b.depth));
  const glm::vec4 dc = a.colour - b.colour;
  const float difference = gap * gap + glm::dot(dc, dc);
  const float weight = float(a.weight + b.weight) / mRules.fullWeight;
  return (mRules.mode == SamplingMode::TwoD ? visibility : 1.0f) * difference + weight;
}

void PixelFragments::mergeAt(int i) {
  mFragments[i] = mergePair(mRules.mode, mFragments[i], mFragments[i + 1], mRules.minNz);
  std::copy(mFragments + i + 2, mFragments + mSize, mFragments + i + 1);
  --mSize;
}

void PixelFragments::add(const MergeFragment& f) {
  int at = mSize;
  while (at > 0 && mFragments[at - 1].depth > f.depth) {
    mFragments[at] = mFragments[at - 1];
    --at;
  }
  mFragments[at] = f;
  ++mSize;
  if (mSize <= mRules.capacity) return;
  // Overflow: the adjacent pair of least cost merges. In 2D a fragment is seen through what
  // is in front of it (its written alpha is alpha x coverage / 4).
  int best = 0;
  float bestCost = 0.0f, visibility = 1.0f;
  for (int i = 0; i + 1 < mSize; ++i) {
    const float cost = mergeCost(i, visibility);
    if (i == 0 || cost < bestCost) {
      best = i;
      bestCost = cost;
    }
    visibility *= 1.0f - mFragments[i].colour.a * float(mFragments[i].coverage()) * 0.25f;
  }
  mergeAt(best);
}

void PixelFragments::mergeClose() {
  for (int i = 0; i + 1 < mSize;) {
    const float a = mFragments[i].depth, b = mFragments[i + 1].depth;
    if (b - a < mRules.closeFactor * mRules.pixelAt(0.5f * (a + b)))
      mergeAt(i);
    else
      ++i;
  }
}

}  // namespace deepimage::mipmap
