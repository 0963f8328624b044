#pragma once
// An RGBA8 texture (sRGB-encoded RGB, linear alpha, as SRGB8_ALPHA8) with a full mip chain,
// sampled in linear light, bilinearly within and linearly between levels
// (GL_LINEAR_MIPMAP_LINEAR) with repeat wrapping.
#include <cstdint>
#include <glm/glm.hpp>
#include <span>
#include <string>
#include <vector>

namespace deepimage {

struct MipLevel {
  int width = 0;
  int height = 0;
  uint32_t offset = 0;            // of its first texel in Texture::texels()
  std::span<const uint8_t> rgba;  // width * height * 4, rows top to bottom
};

class Texture {
 public:
  Texture() = default;
  // Takes one level of RGBA8 pixels and builds the mip chain with a box filter.
  Texture(std::string name, int width, int height, std::vector<uint8_t> rgba);
  // A chain built before (the mesh cache): `texels` holds every level as texels() lays them
  // out, for the sizes the constructor above makes; throws Error when the count disagrees.
  static Texture fromChain(std::string name, int width, int height, std::vector<uint32_t> texels);
  // Copies point their levels at their own texels.
  Texture(const Texture& other);
  Texture& operator=(const Texture& other);
  Texture(Texture&&) noexcept = default;
  Texture& operator=(Texture&&) noexcept = default;

  const std::string& name() const { return mName; }
  int width() const { return mLevels.empty() ? 0 : mLevels[0].width; }
  int height() const { return mLevels.empty() ? 0 : mLevels[0].height; }
  const std::vector<MipLevel>& levels() const { return mLevels; }
  // Every level's RGBA8 texels (R in the low byte), level 0 first: one array that the SIMD
  // span shader gathers from.
  const std::vector<uint32_t>& texels() const { return mTexels; }
  bool hasAlpha() const { return mHasAlpha; }

  // uv: texture coordinates, v = 0 at the bottom row of the image (OpenGL and OBJ convention);
  // lod: log2 of texels per pixel, clamped to the chain. Returns straight linear RGBA.
  glm::vec4 sample(glm::vec2 uv, float lod) const;

 private:
  glm::vec4 sampleLevel(const MipLevel& level, glm::vec2 uv) const;
  void pointLevelsAtTexels();

  std::string mName;
  std::vector<uint32_t> mTexels;
  std::vector<MipLevel> mLevels;
  bool mHasAlpha = false;
};

}  // namespace deepimage
