#pragma once
// A headless OpenGL 4.5 core context through EGL, with no window system: the EGL device
// platform first (NVIDIA's headless path), then Mesa's surfaceless platform (llvmpipe in CI),
// then the default display. The context is made current on the creating thread.
#include <string>

namespace deepimage::gl {

class EglContext {
 public:
  // Throws Error naming every platform tried and why each failed. The KHR_debug callback is
  // installed in debug builds, or when DEEPIMAGE_GL_DEBUG is set in the environment.
  EglContext();
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  void makeCurrent() const;
  // "EGL device platform, NVIDIA Corporation NVIDIA H100 ..., 4.5.0 NVIDIA ..."
  const std::string& description() const { return mDescription; }
  const std::string& renderer() const { return mRenderer; }

 private:
  void* mDisplay = nullptr;
  void* mContext = nullptr;
  std::string mDescription;
  std::string mRenderer;
};

}  // namespace deepimage::gl
