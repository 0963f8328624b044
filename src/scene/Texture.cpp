#include "deepimage/Texture.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "deepimage/Error.h"

namespace deepimage {

namespace {

// One source texel's contribution to a destination texel along one axis.
struct Tap {
  int index;
  float weight;
};

// The source texels under destination texel i when `src` texels shrink to `dst`, weighted by
// how much of each the destination footprint covers. For even sizes this is the 2x2 box
// filter's (2i, 2i+1) pair at weight 1/2; for odd sizes each footprint is (src/dst) texels wide
// so no source texel is dropped, as plain 2x2 averaging with floor() would do at the edge.
std::vector<std::vector<Tap>> footprintTaps(int src, int dst) {
  std::vector<std::vector<Tap>> taps(static_cast<size_t>(dst));
  const double scale = static_cast<double>(src) / dst;
  for (int i = 0; i < dst; ++i) {
    const double lo = i * scale;
    const double hi = (i + 1) * scale;
    for (int s = static_cast<int>(std::floor(lo)); s < src && s < hi; ++s) {
      const double overlap = std::min(hi, s + 1.0) - std::max(lo, static_cast<double>(s));
      if (overlap > 1e-9) taps[i].push_back({s, static_cast<float>(overlap / scale)});
    }
  }
  return taps;
}

MipLevel downsample(const MipLevel& src) {
  MipLevel dst;
  dst.width = std::max(1, src.width / 2);
  dst.height = std::max(1, src.height / 2);
  dst.rgba.resize(static_cast<size_t>(dst.width) * dst.height * 4);
  const auto xTaps = footprintTaps(src.width, dst.width);
  const auto yTaps = footprintTaps(src.height, dst.height);
  for (int y = 0; y < dst.height; ++y) {
    for (int x = 0; x < dst.width; ++x) {
      float sum[4] = {0.0f, 0.0f, 0.0f, 0.0f};
      for (const Tap& ty : yTaps[y]) {
        for (const Tap& tx : xTaps[x]) {
          const float w = tx.weight * ty.weight;
          const uint8_t* p = &src.rgba[(static_cast<size_t>(ty.index) * src.width + tx.index) * 4];
          for (int c = 0; c < 4; ++c) sum[c] += w * p[c];
        }
      }
      uint8_t* q = &dst.rgba[(static_cast<size_t>(y) * dst.width + x) * 4];
      for (int c = 0; c < 4; ++c)
        q[c] = static_cast<uint8_t>(std::clamp(std::lround(sum[c]), 0l, 255l));
    }
  }
  return dst;
}

// floor() for the bounded values below: a truncating conversion and a fix-up for negatives,
// far cheaper than the libm call the baseline x86-64 target makes for std::floor.
inline int floorToInt(float x) {
  const int i = static_cast<int>(x);
  return i - (static_cast<float>(i) > x);
}

// The fractional part, in [0, 1]. Values beyond 2^23 have no fractional part and converting
// them to int could overflow; NaN and infinities also land here, keeping sample() defined.
inline float fract(float x) {
  if (!(std::abs(x) < 8388608.0f)) return 0.0f;
  return x - static_cast<float>(floorToInt(x));
}

// Texel pair and weight along one axis for GL_REPEAT. `t` = fract(coord) * size - 0.5 lies in
// [-0.5, size - 0.5], so its integer part is in [-1, size - 1]; rounding in fract() can give
// exactly 1.0, hence the second test.
inline void wrapPair(float t, int size, int& i0, int& i1, float& frac) {
  int i = floorToInt(t);
  frac = t - static_cast<float>(i);
  if (i < 0) i += size;
  if (i >= size) i -= size;
  i0 = i;
  i1 = (i + 1 == size) ? 0 : i + 1;
}

inline glm::vec4 texel(const uint8_t* p) {
  return glm::vec4(static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]),
                   static_cast<float>(p[3]));
}

}  // namespace

Texture::Texture(std::string name, int width, int height, std::vector<uint8_t> rgba)
    : mName(std::move(name)) {
  if (width <= 0 || height <= 0)
    throw Error("texture '" + mName + "': invalid size " + std::to_string(width) + "x" +
                std::to_string(height));
  if (rgba.size() != static_cast<size_t>(width) * height * 4)
    throw Error("texture '" + mName + "': " + std::to_string(rgba.size()) +
                " bytes of pixels for a " + std::to_string(width) + "x" +
                std::to_string(height) + " RGBA8 image");
  for (size_t i = 3; i < rgba.size(); i += 4) {
    if (rgba[i] != 255) {
      mHasAlpha = true;
      break;
    }
  }
  mLevels.push_back({width, height, std::move(rgba)});
  while (mLevels.back().width > 1 || mLevels.back().height > 1)
    mLevels.push_back(downsample(mLevels.back()));
}

glm::vec4 Texture::sampleLevel(const MipLevel& level, glm::vec2 uv) const {
  // Texel centres at (i + 0.5) / size; v = 0 is the bottom row and rows are stored top down.
  const float x = fract(uv.x) * static_cast<float>(level.width) - 0.5f;
  const float y = fract(1.0f - uv.y) * static_cast<float>(level.height) - 0.5f;
  int x0, x1, y0, y1;
  float fx, fy;
  wrapPair(x, level.width, x0, x1, fx);
  wrapPair(y, level.height, y0, y1, fy);
  const uint8_t* data = level.rgba.data();
  const size_t stride = static_cast<size_t>(level.width) * 4;
  const uint8_t* p00 = data + y0 * stride + static_cast<size_t>(x0) * 4;
  const uint8_t* p10 = data + y0 * stride + static_cast<size_t>(x1) * 4;
  const uint8_t* p01 = data + y1 * stride + static_cast<size_t>(x0) * 4;
  const uint8_t* p11 = data + y1 * stride + static_cast<size_t>(x1) * 4;
  // Lerp rows, then columns: the same weights as the four-term sum, fewer multiplies.
  const glm::vec4 top = texel(p00) + (texel(p10) - texel(p00)) * fx;
  const glm::vec4 bottom = texel(p01) + (texel(p11) - texel(p01)) * fx;
  return (top + (bottom - top) * fy) * (1.0f / 255.0f);
}

glm::vec4 Texture::sample(glm::vec2 uv, float lod) const {
  if (mLevels.empty()) return glm::vec4(1.0f);
  const float maxLod = static_cast<float>(mLevels.size() - 1);
  lod = std::isnan(lod) ? 0.0f : std::clamp(lod, 0.0f, maxLod);
  const int l0 = static_cast<int>(lod);
  const float t = lod - static_cast<float>(l0);
  const glm::vec4 a = sampleLevel(mLevels[l0], uv);
  if (t <= 0.0f || l0 + 1 >= static_cast<int>(mLevels.size())) return a;
  const glm::vec4 b = sampleLevel(mLevels[l0 + 1], uv);
  return a + (b - a) * t;
}

}  // namespace deepimage
