#include "deepimage/Texture.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <utility>

#include "deepimage/Error.h"
#include "deepimage/Srgb.h"
#include "io/SrgbEncodeFast.h"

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

// The next level down of a level of `width` x `height` RGBA8 texels, averaged in linear light
// (as GL's sRGB textures filter): sRGB codes decoded, summed, encoded to the nearest code.
std::vector<uint8_t> downsample(std::span<const uint8_t> src, int width, int height, int dstWidth,
                                int dstHeight) {
  std::vector<uint8_t> dst(static_cast<size_t>(dstWidth) * dstHeight * 4);
  const auto xTaps = footprintTaps(width, dstWidth);
  const auto yTaps = footprintTaps(height, dstHeight);
  for (int y = 0; y < dstHeight; ++y) {
    for (int x = 0; x < dstWidth; ++x) {
      float sum[4] = {0.0f, 0.0f, 0.0f, 0.0f};
      for (const Tap& ty : yTaps[y]) {
        for (const Tap& tx : xTaps[x]) {
          const float w = tx.weight * ty.weight;
          const uint8_t* p = &src[(static_cast<size_t>(ty.index) * width + tx.index) * 4];
          for (int c = 0; c < 3; ++c) sum[c] += w * decodeSrgb8(p[c]);
          sum[3] += w * p[3];
        }
      }
      uint8_t* q = &dst[(static_cast<size_t>(y) * dstWidth + x) * 4];
      for (int c = 0; c < 3; ++c) q[c] = static_cast<uint8_t>(encodeSrgb8Fast(sum[c]));
      q[3] = static_cast<uint8_t>(std::clamp(std::lround(sum[3]), 0l, 255l));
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

}  // namespace

Texture::Texture(std::string name, int width, int height, std::vector<uint8_t> rgba)
    : mName(std::move(name)) {
  if (width <= 0 || height <= 0)
    throw Error("texture '" + mName + "': invalid size " + std::to_string(width) + "x" +
                std::to_string(height));
  if (rgba.size() != static_cast<size_t>(width) * height * 4)
    throw Error("texture '" + mName + "': " + std::to_string(rgba.size()) +
                " bytes of pixels for a " + std::to_string(width) + "x" + std::to_string(height) +
                " RGBA8 image");
  for (size_t i = 3; i < rgba.size(); i += 4) {
    if (rgba[i] != 255) {
      mHasAlpha = true;
      break;
    }
  }
  // Build the chain level by level, then lay every level out in one texel array.
  std::vector<std::vector<uint8_t>> chain;
  std::vector<std::pair<int, int>> sizes{{width, height}};
  chain.push_back(std::move(rgba));
  while (sizes.back().first > 1 || sizes.back().second > 1) {
    const auto [w, h] = sizes.back();
    const int dw = std::max(1, w / 2), dh = std::max(1, h / 2);
    chain.push_back(downsample(chain.back(), w, h, dw, dh));
    sizes.emplace_back(dw, dh);
  }
  size_t total = 0;
  for (const auto& level : chain) total += level.size() / 4;
  if (total > UINT32_MAX)
    throw Error("texture '" + mName + "': too large (" + std::to_string(total) + " texels)");
  mTexels.resize(total);
  uint32_t offset = 0;
  for (size_t i = 0; i < chain.size(); ++i) {
    std::memcpy(mTexels.data() + offset, chain[i].data(), chain[i].size());
    mLevels.push_back({sizes[i].first, sizes[i].second, offset, {}});
    offset += uint32_t(chain[i].size() / 4);
  }
  pointLevelsAtTexels();
}

Texture Texture::fromChain(std::string name, int width, int height, std::vector<uint32_t> texels) {
  Texture t;
  t.mName = std::move(name);
  if (width <= 0 || height <= 0)
    throw Error("texture '" + t.mName + "': invalid size " + std::to_string(width) + "x" +
                std::to_string(height));
  uint64_t offset = 0;
  for (int w = width, h = height;; w = std::max(1, w / 2), h = std::max(1, h / 2)) {
    t.mLevels.push_back({w, h, uint32_t(offset), {}});
    offset += uint64_t(w) * uint64_t(h);
    if (offset > texels.size()) break;
    if (w == 1 && h == 1) break;
  }
  if (offset != texels.size())
    throw Error("texture '" + t.mName + "': " + std::to_string(texels.size()) +
                " texels for the mip chain of a " + std::to_string(width) + "x" +
                std::to_string(height) + " image");
  const size_t base = size_t(width) * size_t(height);
  for (size_t i = 0; i < base && !t.mHasAlpha; ++i) t.mHasAlpha = (texels[i] >> 24) != 255;
  t.mTexels = std::move(texels);
  t.pointLevelsAtTexels();
  return t;
}

Texture::Texture(const Texture& other)
    : mName(other.mName),
      mTexels(other.mTexels),
      mLevels(other.mLevels),
      mHasAlpha(other.mHasAlpha) {
  pointLevelsAtTexels();
}

Texture& Texture::operator=(const Texture& other) {
  if (this != &other) {
    mName = other.mName;
    mTexels = other.mTexels;
    mLevels = other.mLevels;
    mHasAlpha = other.mHasAlpha;
    pointLevelsAtTexels();
  }
  return *this;
}

void Texture::pointLevelsAtTexels() {
  const uint8_t* base = reinterpret_cast<const uint8_t*>(mTexels.data());
  for (MipLevel& l : mLevels)
    l.rgba = {base + size_t(l.offset) * 4, size_t(l.width) * size_t(l.height) * 4};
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
  const uint8_t* row0 = data + static_cast<size_t>(y0) * stride;
  const uint8_t* row1 = data + static_cast<size_t>(y1) * stride;
  const float w00 = (1.0f - fx) * (1.0f - fy);
  const float w10 = fx * (1.0f - fy);
  const float w01 = (1.0f - fx) * fy;
  const float w11 = fx * fy;
  // Texels decoded to linear light before filtering (unpackSrgb8Alpha8's table and scale), as
  // GL filters sRGB textures; then the four taps' weighted sum, in this order on every path.
  auto load = [](const uint8_t* p) {
    return glm::vec4(decodeSrgb8(p[0]), decodeSrgb8(p[1]), decodeSrgb8(p[2]),
                     static_cast<float>(p[3]) * (1.0f / 255.0f));
  };
#if defined(__SSE2__)
  // All four channels of a texel at once: this runs for every textured fragment.
  auto vec = [&](const uint8_t* p) {
    const glm::vec4 t = load(p);
    return _mm_setr_ps(t.r, t.g, t.b, t.a);
  };
  __m128 acc = _mm_mul_ps(vec(row0 + size_t(x0) * 4), _mm_set1_ps(w00));
  acc = _mm_add_ps(acc, _mm_mul_ps(vec(row0 + size_t(x1) * 4), _mm_set1_ps(w10)));
  acc = _mm_add_ps(acc, _mm_mul_ps(vec(row1 + size_t(x0) * 4), _mm_set1_ps(w01)));
  acc = _mm_add_ps(acc, _mm_mul_ps(vec(row1 + size_t(x1) * 4), _mm_set1_ps(w11)));
  alignas(16) float out[4];
  _mm_store_ps(out, acc);
  return glm::vec4(out[0], out[1], out[2], out[3]);
#else
  const glm::vec4 p00 = load(row0 + static_cast<size_t>(x0) * 4);
  const glm::vec4 p10 = load(row0 + static_cast<size_t>(x1) * 4);
  const glm::vec4 p01 = load(row1 + static_cast<size_t>(x0) * 4);
  const glm::vec4 p11 = load(row1 + static_cast<size_t>(x1) * 4);
  glm::vec4 out;
  for (int c = 0; c < 4; ++c)
    out[c] = ((p00[c] * w00 + p10[c] * w10) + p01[c] * w01) + p11[c] * w11;
  return out;
#endif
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
