#include "gl/EglContext.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "deepimage/Error.h"

namespace deepimage::gl {
namespace {

std::string eglErrorName(EGLint e) {
  switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "EGL error 0x%04x", unsigned(e));
      return buf;
    }
  }
}

bool hasExtension(const char* list, const char* name) {
  if (!list) return false;
  const size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

void GLAPIENTRY debugCallback(GLenum, GLenum type, GLuint, GLenum severity, GLsizei,
                              const GLchar* message, const void*) {
  if (severity == GL_DEBUG_SEVERITY_NOTIFICATION) return;
  std::fprintf(stderr, "GL debug%s: %s\n", type == GL_DEBUG_TYPE_ERROR ? " error" : "", message);
}

bool debugRequested() {
#ifndef NDEBUG
  return true;
#else
  const char* env = std::getenv("DEEPIMAGE_GL_DEBUG");
  return env && *env && std::strcmp(env, "0") != 0;
#endif
}

// Initialises the display and creates a 4.5 core context on it; returns false with a reason.
bool tryDisplay(EGLDisplay display, bool debug, EGLContext& context, std::string& why) {
  if (display == EGL_NO_DISPLAY) {
    why = "no display (" + eglErrorName(eglGetError()) + ")";
    return false;
  }
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) {
    why = "eglInitialize failed (" + eglErrorName(eglGetError()) + ")";
    return false;
  }
  const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
  if (!hasExtension(extensions, "EGL_KHR_surfaceless_context")) {
    why = "EGL_KHR_surfaceless_context is missing";
    eglTerminate(display);
    return false;
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    why = "no desktop OpenGL API (" + eglErrorName(eglGetError()) + ")";
    eglTerminate(display);
    return false;
  }
  EGLConfig config = nullptr;
  if (!hasExtension(extensions, "EGL_KHR_no_config_context")) {
    const EGLint attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLint n = 0;
    if (!eglChooseConfig(display, attribs, &config, 1, &n) || n < 1) {
      why = "no config with EGL_OPENGL_BIT";
      eglTerminate(display);
      return false;
    }
  }
  const EGLint contextAttribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                   4,
                                   EGL_CONTEXT_MINOR_VERSION,
                                   5,
                                   EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                   EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                   EGL_CONTEXT_OPENGL_DEBUG,
                                   debug ? EGL_TRUE : EGL_FALSE,
                                   EGL_NONE};
  context = eglCreateContext(display, config, EGL_NO_CONTEXT, contextAttribs);
  if (context == EGL_NO_CONTEXT) {
    why = "no OpenGL 4.5 core context (" + eglErrorName(eglGetError()) + ")";
    eglTerminate(display);
    return false;
  }
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) {
    why = "eglMakeCurrent without a surface failed (" + eglErrorName(eglGetError()) + ")";
    eglDestroyContext(display, context);
    eglTerminate(display);
    return false;
  }
  return true;
}

}  // namespace

EglContext::EglContext() {
  const bool debug = debugRequested();
  const char* clientExtensions = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  std::vector<std::string> tried;
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  std::string why;
  bool ok = false;

  // 1. Devices (EGL_EXT_platform_device): a GPU without any display server.
  if (hasExtension(clientExtensions, "EGL_EXT_platform_device") &&
      hasExtension(clientExtensions, "EGL_EXT_device_enumeration")) {
    auto queryDevices =
        reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (queryDevices && queryDevices(16, devices, &count)) {
      for (EGLint i = 0; i < count && !ok; ++i) {
        display = eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
        ok = tryDisplay(display, debug, context, why);
        if (ok)
          mDescription = "EGL device platform, device " + std::to_string(i);
        else
          tried.push_back("EGL device " + std::to_string(i) + ": " + why);
      }
      if (count == 0) tried.push_back("EGL device platform: no devices");
    } else {
      tried.push_back("EGL device platform: eglQueryDevicesEXT failed");
    }
  } else {
    tried.push_back("EGL device platform: EGL_EXT_platform_device not offered");
  }
  // 2. Mesa's surfaceless platform: llvmpipe or a Mesa GPU driver, no window system.
  if (!ok) {
    if (hasExtension(clientExtensions, "EGL_MESA_platform_surfaceless")) {
      display =
          eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
      ok = tryDisplay(display, debug, context, why);
      if (ok)
        mDescription = "EGL Mesa surfaceless platform";
      else
        tried.push_back("EGL_MESA_platform_surfaceless: " + why);
    } else {
      tried.push_back("EGL_MESA_platform_surfaceless: not offered");
    }
  }
  // 3. Whatever the default display is.
  if (!ok) {
    display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    ok = tryDisplay(display, debug, context, why);
    if (ok)
      mDescription = "EGL default display";
    else
      tried.push_back("EGL default display: " + why);
  }
  if (!ok) {
    std::string message = "no headless OpenGL 4.5 core context could be made; tried:";
    for (const std::string& t : tried) message += "\n  " + t;
    throw Error(message);
  }
  if (const int version = epoxy_gl_version(); version < 45) {
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display, context);
    eglTerminate(display);
    throw Error("the EGL context reports OpenGL " + std::to_string(version / 10) + "." +
                std::to_string(version % 10) + ", not 4.5");
  }
  mDisplay = display;
  mContext = context;
  mRenderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  mDescription +=
      ", " + mRenderer + ", OpenGL " + reinterpret_cast<const char*>(glGetString(GL_VERSION));
  if (debug) {
    glEnable(GL_DEBUG_OUTPUT);
    glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    glDebugMessageCallback(debugCallback, nullptr);
  }
}

EglContext::~EglContext() {
  if (!mDisplay) return;
  eglMakeCurrent(mDisplay, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (mContext) eglDestroyContext(mDisplay, mContext);
  eglTerminate(mDisplay);
  mDisplay = mContext = nullptr;
}

void EglContext::makeCurrent() const {
  if (!eglMakeCurrent(mDisplay, EGL_NO_SURFACE, EGL_NO_SURFACE, mContext))
    throw Error("eglMakeCurrent failed (" + eglErrorName(eglGetError()) + ")");
}

}  // namespace deepimage::gl
