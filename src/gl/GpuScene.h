#pragma once
// A scene on the GPU: each mesh's vertices (position, normal, uv) and indices, every texture's
// mip chain in one buffer of RGBA8 texels with a table of levels; drawn with the capture
// programs' uniforms as the CPU's FragmentShader takes its inputs.
#include <epoxy/gl.h>

#include <string>
#include <vector>

#include "deepimage/Rasterizer.h"
#include "deepimage/Scene.h"

namespace deepimage::gl {

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ebo = 0;
  GLsizei count = 0;
  bool indexed = true;
  bool flat = false;  // normals are face normals in object space
};

class GpuScene {
 public:
  GpuScene() = default;
  GpuScene(const GpuScene&) = delete;
  GpuScene& operator=(const GpuScene&) = delete;
  ~GpuScene() { release(); }

  // Uploads the scene unless it is the one already there.
  void upload(const Scene& s);
  // Draws every instance with the capture program (its uniforms set here).
  void draw(const Scene& s, const View& view, GLuint program, int w, int h, CullMode cull) const;
  void release();

 private:
  const Scene* mScene = nullptr;
  std::string mName;
  size_t mTriangles = 0;
  std::vector<GpuMesh> mMeshes;
  std::vector<int> mTextureLevels;  // per texture: index of its level 0 in the level table
  GLuint mTexels = 0, mLevels = 0;
};

}  // namespace deepimage::gl
