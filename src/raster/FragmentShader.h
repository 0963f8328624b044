#pragma once
// Fragment shading on the CPU: base colour x texture, one directional light plus ambient,
// alpha = base alpha x opacity x texture alpha. Lighting is two-sided because nothing is
// culled by default and every surface of a transparent scene is seen from both sides.
#include <cmath>
#include <glm/glm.hpp>
#include <vector>

#include "deepimage/Fragment.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Scene.h"
#include "raster/MipLog2.h"

namespace deepimage::raster {

struct ShadeMaterial {
  glm::vec4 color;  // rgb, alpha already multiplied by opacity
  const Texture* texture = nullptr;
  glm::vec2 texelsPerUv{0.0f};
  // The texture's levels as tables, for the SIMD span shader's gathers.
  std::vector<int32_t> levelOffset, levelWidth, levelHeight;
};

class FragmentShader {
 public:
  FragmentShader(const Scene& scene, Shading shading) : mShading(shading) {
    mMaterials.reserve(scene.materials.size());
    for (const Material& m : scene.materials) {
      ShadeMaterial s{glm::vec4(glm::vec3(m.baseColor), m.baseColor.a * m.opacity)};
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
  }

  const ShadeMaterial& material(uint32_t index) const {
    return mMaterials[index < mMaterials.size() ? index : 0];
  }

  // lod: log2 of the texel footprint of one pixel, from the uv derivatives.
  uint32_t shade(const ShadeMaterial& m, glm::vec2 uv, glm::vec2 dUvDx, glm::vec2 dUvDy,
                 glm::vec3 normal) const {
    switch (mShading) {
      case Shading::Uv: return packRgba8(glm::vec4(uv - glm::floor(uv), 0.0f, 1.0f));
      case Shading::Normal: {
        const glm::vec3 n = safeNormalize(normal);
        return packRgba8(glm::vec4(n * 0.5f + 0.5f, 1.0f));
      }
      default: break;
    }
    glm::vec3 factor(1.0f);
    if (mShading == Shading::Lit) factor = lightFactor(normal);
    return finish(m, uv, dUvDx, dUvDy, factor);
  }

  // The colour of a lit or unlit fragment given its lighting factor per channel (1 unlit):
  // where the SIMD span shader (SpanShader.h) hands textured fragments back.
  uint32_t finish(const ShadeMaterial& m, glm::vec2 uv, glm::vec2 dUvDx, glm::vec2 dUvDy,
                  glm::vec3 factor) const {
    glm::vec4 c = m.color;
    if (m.texture) c *= m.texture->sample(uv, lod(m, dUvDx, dUvDy));
    if (mShading == Shading::Lit) c = glm::vec4(glm::vec3(c) * factor, c.a);
    return packRgba8(c);
  }

  glm::vec3 lightFactor(glm::vec3 normal) const {
    const float diffuse = std::abs(glm::dot(safeNormalize(normal), mToLight));
    return mAmbient + mLight * diffuse;
  }

  Shading shading() const { return mShading; }
  glm::vec3 toLight() const { return mToLight; }
  glm::vec3 light() const { return mLight; }
  glm::vec3 ambient() const { return mAmbient; }

  static float lod(const ShadeMaterial& m, glm::vec2 dUvDx, glm::vec2 dUvDy) {
    const glm::vec2 dx = dUvDx * m.texelsPerUv;
    const glm::vec2 dy = dUvDy * m.texelsPerUv;
    const float rho2 = std::max(glm::dot(dx, dx), glm::dot(dy, dy));
    return rho2 > 0.0f ? 0.5f * mipLog2(rho2) : 0.0f;
  }

 private:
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
