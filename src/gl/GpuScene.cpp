#include "gl/GpuScene.h"

#include <algorithm>
#include <cstring>
#include <glm/gtc/type_ptr.hpp>

#include "deepimage/Srgb.h"
#include "gl/shaders/GlShared.h"

namespace deepimage::gl {

void GpuScene::release() {
  for (GpuMesh& m : mMeshes) {
    glDeleteVertexArrays(1, &m.vao);
    glDeleteBuffers(1, &m.vbo);
    if (m.ebo) glDeleteBuffers(1, &m.ebo);
  }
  if (mTexels) glDeleteBuffers(1, &mTexels);
  if (mLevels) glDeleteBuffers(1, &mLevels);
  mTexels = mLevels = 0;
  mMeshes.clear();
  mTextureLevels.clear();
  mScene = nullptr;
}

void GpuScene::upload(const Scene& s) {
  if (mScene == &s && mName == s.name && mTriangles == s.triangleCount()) return;
  release();
  for (const Mesh& mesh : s.meshes) {
    GpuMesh g;
    g.flat = mesh.normals.empty();
    std::vector<float> v;
    auto push = [&v](glm::vec3 p, glm::vec3 n, glm::vec2 uv) {
      v.insert(v.end(), {p.x, p.y, p.z, n.x, n.y, n.z, uv.x, uv.y});
    };
    const bool hasUvs = !mesh.uvs.empty();
    if (g.flat) {
      // Face normals need one vertex per corner; the CPU computes them the same way.
      g.indexed = false;
      for (size_t t = 0; t < mesh.triangleCount(); ++t) {
        const uint32_t* idx = &mesh.indices[3 * t];
        const glm::vec3 n = glm::cross(mesh.positions[idx[1]] - mesh.positions[idx[0]],
                                       mesh.positions[idx[2]] - mesh.positions[idx[0]]);
        for (int i = 0; i < 3; ++i)
          push(mesh.positions[idx[i]], n, hasUvs ? mesh.uvs[idx[i]] : glm::vec2(0.0f));
      }
      g.count = GLsizei(mesh.triangleCount() * 3);
    } else {
      for (size_t i = 0; i < mesh.positions.size(); ++i)
        push(mesh.positions[i], mesh.normals[i], hasUvs ? mesh.uvs[i] : glm::vec2(0.0f));
      g.count = GLsizei(mesh.indices.size());
    }
    glCreateVertexArrays(1, &g.vao);
    glCreateBuffers(1, &g.vbo);
    glNamedBufferStorage(g.vbo, GLsizeiptr(std::max<size_t>(v.size(), 1) * sizeof(float)),
                         v.empty() ? nullptr : v.data(), 0);
    glVertexArrayVertexBuffer(g.vao, 0, g.vbo, 0, 8 * sizeof(float));
    const GLuint attribOffsets[3] = {0, 3, 6};
    const GLint sizes[3] = {3, 3, 2};
    for (GLuint a = 0; a < 3; ++a) {
      glEnableVertexArrayAttrib(g.vao, a);
      glVertexArrayAttribFormat(g.vao, a, sizes[a], GL_FLOAT, GL_FALSE,
                                attribOffsets[a] * sizeof(float));
      glVertexArrayAttribBinding(g.vao, a, 0);
    }
    if (g.indexed) {
      glCreateBuffers(1, &g.ebo);
      glNamedBufferStorage(g.ebo, GLsizeiptr(std::max<size_t>(mesh.indices.size(), 1) * 4),
                           mesh.indices.empty() ? nullptr : mesh.indices.data(), 0);
      glVertexArrayElementBuffer(g.vao, g.ebo);
    }
    mMeshes.push_back(g);
  }
  // Every level of every texture in one buffer of RGBA8 texels, and a table of levels.
  std::vector<uint32_t> texels;
  std::vector<uint32_t> levels;  // offset, width, height, 0 per level
  for (const Texture& t : s.textures) {
    mTextureLevels.push_back(int(levels.size() / 4));
    for (const MipLevel& l : t.levels()) {
      levels.insert(levels.end(),
                    {uint32_t(texels.size()), uint32_t(l.width), uint32_t(l.height), 0u});
      const size_t n = size_t(l.width) * size_t(l.height);
      texels.resize(texels.size() + n);
      std::memcpy(texels.data() + texels.size() - n, l.rgba.data(), n * 4);
    }
  }
  texels.push_back(0);
  levels.insert(levels.end(), {0u, 1u, 1u, 0u});
  glCreateBuffers(1, &mTexels);
  glNamedBufferStorage(mTexels, GLsizeiptr(texels.size() * 4), texels.data(), 0);
  glCreateBuffers(1, &mLevels);
  glNamedBufferStorage(mLevels, GLsizeiptr(levels.size() * 4), levels.data(), 0);
  mScene = &s;
  mName = s.name;
  mTriangles = s.triangleCount();
}

void GpuScene::draw(const Scene& s, const View& view, GLuint program, int w, int h,
                    CullMode cull) const {
  glUseProgram(program);
  const glm::mat4 viewMatrix = view.camera.viewMatrix();
  const glm::mat4 viewProj = view.camera.projectionMatrix(float(w) / float(h)) * viewMatrix;
  const GLint locMvp = glGetUniformLocation(program, "uModelViewProj");
  const GLint locMv = glGetUniformLocation(program, "uModelView");
  const GLint locNormal = glGetUniformLocation(program, "uNormalMatrix");
  const GLint locColor = glGetUniformLocation(program, "uColor");
  const GLint locTextured = glGetUniformLocation(program, "uTextured");
  const GLint locTexels = glGetUniformLocation(program, "uTexelsPerUv");
  const GLint locLevels = glGetUniformLocation(program, "uMipLevels");
  const GLint locBase = glGetUniformLocation(program, "uTextureLevels");
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_TEXELS, mTexels);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_TEXTURE_LEVELS, mLevels);
  const glm::vec3 toLight = -glm::normalize(s.light.direction);
  glUniform3fv(glGetUniformLocation(program, "uToLight"), 1, glm::value_ptr(toLight));
  glUniform3fv(glGetUniformLocation(program, "uLight"), 1, glm::value_ptr(s.light.color));
  glUniform3fv(glGetUniformLocation(program, "uAmbient"), 1, glm::value_ptr(s.light.ambient));
  if (const GLint loc = glGetUniformLocation(program, "uCull"); loc >= 0)
    glUniform1i(loc, cull == CullMode::Back ? 1 : cull == CullMode::Front ? 2 : 0);
  if (const GLint loc = glGetUniformLocation(program, "uViewport"); loc >= 0) {
    // The CPU's viewport and guard band (TriangleSetup.cpp: 16384 pixels each side).
    constexpr float kGuardBandPixels = 16384.0f;
    glUniform2f(loc, float(w), float(h));
    glUniform2f(glGetUniformLocation(program, "uGuard"), 2.0f * kGuardBandPixels / float(w),
                2.0f * kGuardBandPixels / float(h));
  }
  for (const Instance& inst : s.instances) {
    const Mesh& mesh = s.meshes[inst.mesh];
    const GpuMesh& g = mMeshes[inst.mesh];
    if (g.count == 0) continue;
    const glm::mat4 mvp = viewProj * inst.transform;
    const glm::mat4 mv = viewMatrix * inst.transform;
    glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(inst.transform)));
    // Face normals from object-space corners turn with the normal matrix, and flip where the
    // transform mirrors, to stay the world-space cross product the CPU takes.
    if (g.flat && glm::determinant(glm::mat3(inst.transform)) < 0.0f) normalMatrix = -normalMatrix;
    glUniformMatrix4fv(locMvp, 1, GL_FALSE, glm::value_ptr(mvp));
    glUniformMatrix4fv(locMv, 1, GL_FALSE, glm::value_ptr(mv));
    glUniformMatrix3fv(locNormal, 1, GL_FALSE, glm::value_ptr(normalMatrix));
    // The material, as FragmentShader resolves it (an out-of-range index falls back to 0).
    uint32_t mi = inst.material.value_or(mesh.material);
    glm::vec4 color(1.0f);
    int texture = -1;
    if (!s.materials.empty()) {
      const Material& m = s.materials[mi < s.materials.size() ? mi : 0];
      color = glm::vec4(srgbToLinear(glm::vec3(m.baseColor)), m.baseColor.a * m.opacity);
      if (m.diffuseTexture >= 0 && size_t(m.diffuseTexture) < s.textures.size())
        texture = m.diffuseTexture;
    }
    glUniform4fv(locColor, 1, glm::value_ptr(color));
    glUniform1i(locTextured, texture >= 0);
    if (texture >= 0) {
      const Texture& t = s.textures[size_t(texture)];
      glUniform1i(locBase, mTextureLevels[size_t(texture)]);
      glUniform2f(locTexels, float(t.width()), float(t.height()));
      glUniform1i(locLevels, GLint(t.levels().size()));
    }
    glBindVertexArray(g.vao);
    if (g.indexed)
      glDrawElements(GL_TRIANGLES, g.count, GL_UNSIGNED_INT, nullptr);
    else
      glDrawArrays(GL_TRIANGLES, 0, g.count);
  }
  glBindVertexArray(0);
}

}  // namespace deepimage::gl
