#pragma once
// Fragment shading on the CPU, in linear light: base colour (sRGB, decoded) x texture (texels
// decoded before filtering), one directional light plus ambient, alpha = base alpha x opacity x
// texture alpha; stored sRGB8_ALPHA8 (packSrgb8Alpha8). Lighting is two-sided because nothing is
// culled by default and every surface of a transparent scene is seen from both sides.
#include <cmath>
#include <glm/glm.hpp>
#include <vector>

#include "deepimage/Fragment.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Scene.h"
#include "raster/MipLog2.h"
#include "raster/SpanShader.h"

namespace deepimage::raster {

struct ShadeMaterial {
  glm::vec4 color;  // linear rgb, alpha already multiplied by opacity
  const Texture* texture = nullptr;
  glm::vec2 texelsPerUv{0.0f};
  // The texture's levels as tables, for the SIMD span shader's gathers.
  std::vector<int32_t> levelOffset, levelWidth, levelHeight;
  // This material under the shader's mode and light, as the SIMD span shader takes it; set
  // once here, not per triangle.
  SpanShading span{};
  // False for a texture without levels (default-constructed), which samples as white in the
  // scalar path only.
  bool spanReady = true;
};

class FragmentShader {
 public:
  FragmentShader(const Scene& scene, Shading shading) : mShading(shading) {
    mMaterials.reserve(scene.materials.size());
    for (const Material& m : scene.materials) {
      ShadeMaterial s{glm::vec4(srgbToLinear(glm::vec3(m.baseColor)), m.baseColor.a * m.opacity)};
      if (m.diffuseTexture >= 0 && size_t(m.diffuseTexture) < scene.textures.size()) {
        s.texture = &scene.textures[size_t(m.diffuseTexture)];
        s.texelsPerUv = glm::vec2(float(s.texture->width()), float(s.texture->height()));
        for (const MipLevel& l : s.texture->levels()) {
          s.levelOffset.push_back(int32_t(l.offset));
          s.levelWidth.push_back(l.width);
          s.levelHeight.push_back(l.height);
        }
      }
      mMaterials.push_back(s);
    }
    if (mMaterials.empty()) mMaterials.push_back(ShadeMaterial{glm::vec4(1.0f)});
    mToLight = -glm::normalize(scene.light.direction);
    mLight = scene.light.color;
    mAmbient = scene.light.ambient;
    // After every push_back: the span shadings point into the materials' own tables.
    for (ShadeMaterial& s : mMaterials) setUpSpan(s);
  }

  // Not copyable: each material's span shading points into that material's own tables.
  FragmentShader(const FragmentShader&) = delete;
  FragmentShader& operator=(const FragmentShader&) = delete;

  const ShadeMaterial& material(uint32_t index) const {
    return mMaterials[index < mMaterials.size() ? index : 0];
  }

  // lod: log2 of the texel footprint of one pixel, from the uv derivatives.
  uint32_t shade(const ShadeMaterial& m, glm::vec2 uv, glm::vec2 dUvDx, glm::vec2 dUvDy,
                 glm::vec3 normal) const {
    switch (mShading) {
      // The visualisations' values are the codes a PNG shows (value x 255), not light.
      case Shading::Uv: return packRgba8(glm::vec4(uv - glm::floor(uv), 0.0f, 1.0f));
      case Shading::Normal: {
        const glm::vec3 n = safeNormalize(normal);
        return packRgba8(glm::vec4(n * 0.5f + 0.5f, 1.0f));
      }
      case Shading::Constant: return m.span.constantRgba;
      default: break;
    }
    glm::vec4 c = m.color;
    if (m.texture) c *= m.texture->sample(uv, lod(m, dUvDx, dUvDy));
    if (mShading == Shading::Lit) {
      const float diffuse = std::abs(glm::dot(safeNormalize(normal), mToLight));
      c = glm::vec4(glm::vec3(c) * (mAmbient + mLight * diffuse), c.a);
    }
    return packSrgb8Alpha8(c);
  }

  static float lod(const ShadeMaterial& m, glm::vec2 dUvDx, glm::vec2 dUvDy) {
    const glm::vec2 dx = dUvDx * m.texelsPerUv;
    const glm::vec2 dy = dUvDy * m.texelsPerUv;
    const float rho2 = std::max(glm::dot(dx, dx), glm::dot(dy, dy));
    return rho2 > 0.0f ? 0.5f * mipLog2(rho2) : 0.0f;
  }

 private:
  void setUpSpan(ShadeMaterial& m) const {
    SpanShading& ss = m.span;
    switch (mShading) {
      case Shading::Lit: ss.mode = SpanMode::Lit; break;
      case Shading::Unlit: ss.mode = SpanMode::Unlit; break;
      case Shading::Uv: ss.mode = SpanMode::Uv; break;
      case Shading::Normal: ss.mode = SpanMode::Normal; break;
      case Shading::Constant: ss.mode = SpanMode::Constant; break;
    }
    ss.textured = m.texture != nullptr && (ss.mode == SpanMode::Lit || ss.mode == SpanMode::Unlit);
    if (ss.textured) {
      SpanTexture& tex = ss.texture;
      tex.texels = m.texture->texels().data();
      tex.levelOffset = m.levelOffset.data();
      tex.levelWidth = m.levelWidth.data();
      tex.levelHeight = m.levelHeight.data();
      tex.levels = int(m.levelOffset.size());
      tex.texelsPerUv[0] = m.texelsPerUv.x;
      tex.texelsPerUv[1] = m.texelsPerUv.y;
      m.spanReady = tex.levels > 0;
    }
    for (int c = 0; c < 4; ++c) ss.color[c] = m.color[c];
    ss.constantRgba = packSrgb8Alpha8(m.color);
    for (int c = 0; c < 3; ++c) {
      ss.toLight[c] = mToLight[c];
      ss.light[c] = mLight[c];
      ss.ambient[c] = mAmbient[c];
    }
  }

  static glm::vec3 safeNormalize(glm::vec3 n) {
    const float len2 = glm::dot(n, n);
    return len2 > 0.0f ? n * (1.0f / std::sqrt(len2)) : glm::vec3(0.0f, 0.0f, 1.0f);
  }

  Shading mShading;
  std::vector<ShadeMaterial> mMaterials;
  glm::vec3 mToLight{0.0f, 1.0f, 0.0f};
  glm::vec3 mLight{1.0f};
  glm::vec3 mAmbient{0.0f};
};

}  // namespace deepimage::raster
