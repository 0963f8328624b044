// The viewer's window and loop. Frames come from a FrameWorker thread; this thread polls the
// window, moves the camera, uploads each finished frame into a texture and draws it with the
// panel over it. The GL backend renders in its own headless EGL context on the worker thread
// and its image is read back and shown through the same texture (EGL and GLX contexts cannot
// share objects), so both backends show the same pixels the same way.
#include <epoxy/gl.h>
// epoxy first: GLFW must not pull in a GL header of its own.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <sys/resource.h>

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <vector>

#include "FrameWorker.h"
#include "Viewer.h"
#include "ViewerPanel.h"
#include "deepimage/AtomicFile.h"
#include "deepimage/Error.h"
#include "deepimage/ImageIO.h"
#include "deepimage/Srgb.h"
#include "util/Statistics.h"

namespace deepimage::viewer {

void checkDisplay() {
  const char* x = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((!x || !*x) && (!wayland || !*wayland))
    throw Error(
        "deepimage view needs a display and none is set (DISPLAY is empty); for a "
        "scripted run without one: xvfb-run deepimage view ...");
}

namespace {

constexpr const char* kVertexShader = R"(#version 450 core
void main() {
  vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  gl_Position = vec4(p, 0.0, 1.0);
})";

// The frame is linear light, premultiplied over the scene's opaque background: shown in sRGB
// with the curve writePng encodes by, row 0 at the top.
constexpr const char* kFragmentShader = R"(#version 450 core
layout(binding = 0) uniform sampler2D frame;
uniform vec2 viewport;
out vec4 colour;
vec3 encode(vec3 l) {
  return mix(l * 12.92, 1.055 * pow(l, vec3(1.0 / 2.4)) - 0.055, greaterThan(l, vec3(0.0031308)));
}
void main() {
  vec2 uv = gl_FragCoord.xy / viewport;
  vec4 c = texture(frame, vec2(uv.x, 1.0 - uv.y));
  colour = vec4(encode(clamp(c.rgb, 0.0, 1.0)), 1.0);
})";

GLuint compile(GLenum type, const char* source) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[1024] = {};
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw Error(std::string("viewer: the display shader does not compile: ") + log);
  }
  return s;
}

// The window's GL objects: the frame's float texture, and its sRGB encoding (done once a frame,
// into an 8-bit texture) that every redraw of the window only copies: on llvmpipe the encode's
// pow per pixel is the display's main cost, and the window redraws several times a frame.
class FrameDisplay {
 public:
  FrameDisplay() {
    mProgram = glCreateProgram();
    const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
    glAttachShader(mProgram, vs);
    glAttachShader(mProgram, fs);
    glLinkProgram(mProgram);
    glDeleteShader(vs);
    glDeleteShader(fs);
    mViewport = glGetUniformLocation(mProgram, "viewport");
    glCreateVertexArrays(1, &mVao);
    glCreateFramebuffers(1, &mFramebuffer);
  }
  ~FrameDisplay() {
    glDeleteFramebuffers(1, &mFramebuffer);
    glDeleteTextures(1, &mTexture);
    glDeleteTextures(1, &mEncoded);
    glDeleteVertexArrays(1, &mVao);
    glDeleteProgram(mProgram);
  }
  void upload(const Image& image) {
    if (image.width != mWidth || image.height != mHeight) {
      glDeleteTextures(1, &mTexture);
      glDeleteTextures(1, &mEncoded);
      mTexture = texture(GL_RGBA32F, image.width, image.height);
      mEncoded = texture(GL_RGBA8, image.width, image.height);
      glNamedFramebufferTexture(mFramebuffer, GL_COLOR_ATTACHMENT0, mEncoded, 0);
      mWidth = image.width;
      mHeight = image.height;
    }
    glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
    glTextureSubImage2D(mTexture, 0, 0, 0, image.width, image.height, GL_RGBA, GL_FLOAT,
                        image.pixels.data());
    glBindFramebuffer(GL_FRAMEBUFFER, mFramebuffer);
    glViewport(0, 0, mWidth, mHeight);
    glUseProgram(mProgram);
    glUniform2f(mViewport, float(mWidth), float(mHeight));
    glBindTextureUnit(0, mTexture);
    glBindVertexArray(mVao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
  }
  void draw(int width, int height) const {
    glViewport(0, 0, width, height);
    glClearColor(0.1f, 0.1f, 0.1f, 1.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    if (mWidth == 0) return;
    // A frame of another size (the window was resized while it rendered) is stretched.
    glBlitNamedFramebuffer(mFramebuffer, 0, 0, 0, mWidth, mHeight, 0, 0, width, height,
                           GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }

 private:
  static GLuint texture(GLenum format, int width, int height) {
    GLuint t = 0;
    glCreateTextures(GL_TEXTURE_2D, 1, &t);
    glTextureStorage2D(t, 1, format, width, height);
    glTextureParameteri(t, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(t, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTextureParameteri(t, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTextureParameteri(t, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return t;
  }

  GLuint mProgram = 0, mVao = 0, mTexture = 0, mEncoded = 0, mFramebuffer = 0;
  GLint mViewport = -1;
  int mWidth = 0, mHeight = 0;
};

// The window as shown, the panel included: 8-bit sRGB codes read back, written as a PNG of the
// same codes (writePng encodes what kSrgbDecode decodes back to the code).
void writeWindowPng(const std::string& path, int width, int height) {
  std::vector<uint8_t> rgba(size_t(width) * size_t(height) * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  Image image(width, height);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const uint8_t* p = &rgba[(size_t(height - 1 - y) * size_t(width) + size_t(x)) * 4];
      image.at(x, y) = glm::vec4(kSrgbDecode[p[0]], kSrgbDecode[p[1]], kSrgbDecode[p[2]], 1.0f);
    }
  writePng(path, image);
}

double shortest(float v) {  // the float's shortest decimal, so that the JSON reads as typed
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text, v).ptr;
  return std::strtod(std::string(text, end).c_str(), nullptr);
}

nlohmann::json vec3Json(glm::vec3 v) {
  return nlohmann::json::array({shortest(v.x), shortest(v.y), shortest(v.z)});
}

// docs/SCENE-FORMAT.md's views[i], ready to paste into a scene file.
std::string viewJson(const Camera& c, const std::string& name) {
  nlohmann::ordered_json j;
  j["name"] = name;
  if (c.projection == Projection::Orthographic) j["projection"] = "orthographic";
  j["eye"] = vec3Json(c.eye);
  j["target"] = vec3Json(c.target);
  j["up"] = vec3Json(c.up);
  if (c.projection == Projection::Orthographic)
    j["height"] = shortest(c.orthoHeight);
  else
    j["fov"] = shortest(c.fovYDegrees);
  j["near"] = shortest(c.nearPlane);
  j["far"] = shortest(c.farPlane);
  return j.dump(2) + "\n";
}

// Through the output policy and write-then-rename, as every file deepimage writes.
void writeText(const std::string& path, const std::string& text) {
  io::checkOutputPath(path, ".json");
  io::writeAtomically(path, [&](const std::filesystem::path& temp) {
    std::FILE* f = std::fopen(temp.c_str(), "wb");
    if (!f) throw FileError(path, io::systemReason("cannot open for writing"));
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    if (std::fclose(f) != 0 || !ok) throw FileError(path, io::systemReason("could not write"));
  });
}

double processCpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

struct GlfwSession {
  GlfwSession() {
    checkDisplay();
    const char* x = std::getenv("DISPLAY");
    glfwSetErrorCallback([](int, const char* what) { std::fprintf(stderr, "glfw: %s\n", what); });
    if (!glfwInit())
      throw Error(std::string("deepimage view: cannot open the display '") + (x ? x : "") +
                  "' (GLFW could not start)");
  }
  ~GlfwSession() { glfwTerminate(); }
};

struct Input {
  double scroll = 0.0;
};

class Viewer {
 public:
  explicit Viewer(const ViewerLaunch& launch)
      : mLaunch(launch),
        mRig(launch.start.camera),
        mWorker(*launch.scene, [] { glfwPostEmptyEvent(); }) {
    mPanel.settings = launch.settings;
    mPanel.continuous = launch.frames > 0 && !launch.script;
  }

  int run(GLFWwindow* window);

 private:
  void handleInput(GLFWwindow* window, double seconds);
  bool submitNext();
  void received(FrameResult result);
  void save(const PanelActions& a);
  void summary() const;

  const ViewerLaunch& mLaunch;
  CameraRig mRig;
  FrameWorker mWorker;
  PanelState mPanel;
  std::optional<FrameDisplay> mDisplay;
  std::optional<FrameResult> mLast;
  Input mInput;
  glm::dvec2 mMouse{0.0};
  bool mDirty = true;  // something changed since the last frame was asked for
  bool mShowPanel = true;
  int mWidth = 0, mHeight = 0;            // the framebuffer's
  int mNextFrame = 0;                     // the next frame index to ask for
  int mShown = 0;                         // frames shown
  int mResizedFor = -1;                   // the script frame whose window_size was applied
  std::string mPendingDeep;               // a deep save waits for the next frame
  std::vector<std::string> mWindowShots;  // window screenshots due once this frame is drawn
  std::vector<double> mShownAt, mFrameMs, mWorkerMs;
  double mCpuStart = 0.0;
  util::Clock::time_point mStart = util::Clock::now();
  int mFailures = 0;
};

void Viewer::handleInput(GLFWwindow* window, double seconds) {
  const ImGuiIO& io = ImGui::GetIO();
  glm::dvec2 mouse;
  glfwGetCursorPos(window, &mouse.x, &mouse.y);
  const glm::dvec2 delta = mouse - mMouse;
  mMouse = mouse;
  if (mLaunch.script) return;  // a script drives the camera
  CameraMotion m;
  m.seconds = float(seconds);
  if (!io.WantCaptureKeyboard) {
    auto key = [&](int k) { return glfwGetKey(window, k) == GLFW_PRESS ? 1.0f : 0.0f; };
    m.move = {key(GLFW_KEY_D) - key(GLFW_KEY_A), key(GLFW_KEY_E) - key(GLFW_KEY_Q),
              key(GLFW_KEY_W) - key(GLFW_KEY_S)};
    m.speed = key(GLFW_KEY_LEFT_SHIFT) > 0 ? 4.0f : 1.0f;
  }
  if (!io.WantCaptureMouse) {
    if (glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS ||
        glfwGetMouseButton(window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS)
      m.turn = glm::vec2(float(delta.x), float(-delta.y)) * 0.005f;  // drag down: look down
    m.zoom = float(mInput.scroll);
  }
  mInput.scroll = 0.0;
  if (mRig.apply(m)) mDirty = true;
}

bool Viewer::submitNext() {
  FrameRequest r;
  r.serial = uint64_t(mNextFrame);
  if (mLaunch.script) {
    if (mNextFrame >= mLaunch.script->frames) return false;
    for (const ScriptKeyframe& k : mLaunch.script->keyframes)
      if (k.frame == mNextFrame) {
        for (const auto& [key, value] : k.set) setSetting(mPanel.settings, key, value);
        r.deepOut = k.deepOut;
      }
    mRig.setCamera(mLaunch.script->cameraAt(mNextFrame, mLaunch.start.camera));
  } else if (mLaunch.frames > 0 && mNextFrame >= mLaunch.frames) {
    return false;
  }
  if (!mPendingDeep.empty()) r.deepOut = std::exchange(mPendingDeep, "");
  r.settings = mPanel.settings;
  r.camera = mRig.camera();
  r.width = mWidth;
  r.height = mHeight;
  mWorker.submit(std::move(r));
  ++mNextFrame;
  mDirty = false;
  return true;
}

void Viewer::received(FrameResult result) {
  if (!result.error.empty()) {
    ++mFailures;
    if (mLaunch.script || mLaunch.exit) std::fprintf(stderr, "view: %s\n", result.error.c_str());
  } else {
    mDisplay->upload(result.request.settings.overlay && result.overlay.width > 0
                         ? result.overlay
                         : result.frame.image);
  }
  recordFrame(mPanel, result);
  ++mShown;
  mShownAt.push_back(util::msSince(mStart));
  mFrameMs.push_back(result.frameMs);
  mWorkerMs.push_back(result.wallMs);
  if (mShownAt.size() >= 2) {
    const size_t n = std::min<size_t>(mShownAt.size() - 1, 16);
    mPanel.shownFps = 1000.0 * double(n) / (mShownAt.back() - mShownAt[mShownAt.size() - 1 - n]);
  }
  if (result.wroteDeep) mPanel.message = "wrote " + result.request.deepOut;
  if (mLaunch.script) {
    for (const ScriptKeyframe& k : mLaunch.script->keyframes) {
      if (k.frame != int(result.request.serial)) continue;
      if (!result.error.empty())
        throw Error("view: script frame " + std::to_string(k.frame) +
                    " did not render: " + result.error);
      if (!k.screenshot.empty()) {
        // What the window shows: the image, or with the overlay on its false colour.
        writeImage(k.screenshot, result.overlay.width > 0 ? result.overlay : result.frame.image);
        std::printf("wrote %s (frame %d: %s)\n", k.screenshot.c_str(), k.frame,
                    result.describe.c_str());
      }
      if (!k.saveView.empty()) {
        writeText(k.saveView, viewJson(result.request.camera, "viewer"));
        std::printf("wrote %s (frame %d)\n", k.saveView.c_str(), k.frame);
      }
      if (!k.deepOut.empty()) std::printf("wrote %s (frame %d)\n", k.deepOut.c_str(), k.frame);
      if (!k.windowScreenshot.empty()) mWindowShots.push_back(k.windowScreenshot);
    }
  }
  mLast = std::move(result);
}

void Viewer::save(const PanelActions& a) {
  try {
    if ((a.saveImagePng || a.saveImageExr) && mLast && mLast->error.empty()) {
      const std::string path = mPanel.saveBase + (a.saveImagePng ? ".png" : ".exr");
      writeImage(path, mLast->frame.image);
      mPanel.message = "wrote " + path;
    }
    if (a.saveDeep) {
      mPendingDeep = mPanel.saveBase + "-deep.exr";
      mPanel.message = "the next frame writes " + mPendingDeep;
      mDirty = true;
    }
    if (a.saveView) {
      const std::string path = mPanel.saveBase + ".json";
      const std::string text = viewJson(mRig.camera(), "viewer");
      writeText(path, text);
      std::printf("%s", text.c_str());
      ImGui::SetClipboardText(text.c_str());
      mPanel.message = "wrote " + path + " (and copied it)";
    }
  } catch (const std::exception& e) {
    mPanel.message = e.what();
  }
}

void Viewer::summary() const {
  if (mShownAt.size() < 2) return;
  // Frame 0 carries the backend's start (a GL context, first allocations): left out.
  std::vector<double> periods, frame(mFrameMs.begin() + 1, mFrameMs.end()),
      worker(mWorkerMs.begin() + 1, mWorkerMs.end());
  for (size_t i = 1; i < mShownAt.size(); ++i) periods.push_back(mShownAt[i] - mShownAt[i - 1]);
  const double seconds = (mShownAt.back() - mShownAt.front()) / 1000.0;
  const double shownMs = util::median(periods);
  const double frameMs = util::median(frame);
  std::printf(
      "view: %zu frames shown in %.2f s after the first: %.2f frames/s; median shown frame "
      "%.2f ms, backend frame (capture + resolve) %.2f ms, worker %.2f ms: the viewer adds "
      "%+.1f%%; process CPU %.2f s\n",
      periods.size(), seconds, double(periods.size()) / seconds, shownMs, frameMs,
      util::median(worker), 100.0 * (shownMs / frameMs - 1.0), processCpuSeconds() - mCpuStart);
}

int Viewer::run(GLFWwindow* window) {
  glfwSetWindowUserPointer(window, &mInput);
  glfwSetScrollCallback(window, [](GLFWwindow* w, double, double y) {
    ImGui_ImplGlfw_ScrollCallback(w, 0.0, y);
    static_cast<Input*>(glfwGetWindowUserPointer(w))->scroll += y;
  });
  mDisplay.emplace();
  mShowPanel = mLaunch.panel;
  mCpuStart = processCpuSeconds();
  glfwGetCursorPos(window, &mMouse.x, &mMouse.y);
  auto lastTime = util::Clock::now();
  const int total = mLaunch.script ? mLaunch.script->frames : mLaunch.frames;
  bool prevTab = false, prevF1 = false;
  while (!glfwWindowShouldClose(window)) {
    // Sleep while nothing moves and the frame is in flight: the worker gets the cores.
    const bool keysHeld =
        !mLaunch.script && (glfwGetKey(window, GLFW_KEY_W) || glfwGetKey(window, GLFW_KEY_A) ||
                            glfwGetKey(window, GLFW_KEY_S) || glfwGetKey(window, GLFW_KEY_D) ||
                            glfwGetKey(window, GLFW_KEY_Q) || glfwGetKey(window, GLFW_KEY_E));
    if (mWorker.busy() || (!mDirty && !mPanel.continuous && !mLaunch.script))
      // Twice a second is enough for the in-flight timer, and each redraw (llvmpipe, the X
      // server's copy) takes CPU from the frame.
      glfwWaitEventsTimeout(keysHeld ? 1.0 / 60.0 : 0.5);
    else
      glfwPollEvents();
    const auto now = util::Clock::now();
    const double seconds = std::chrono::duration<double>(now - lastTime).count();
    lastTime = now;
    // A script's resize, before the frame it belongs to: the frame follows the window.
    if (mLaunch.script && !mWorker.busy())
      for (const ScriptKeyframe& k : mLaunch.script->keyframes)
        if (k.frame == mNextFrame && k.windowSize && mResizedFor != mNextFrame) {
          glfwSetWindowSize(window, k.windowSize->x, k.windowSize->y);
          mResizedFor = mNextFrame;
        }
    glfwGetFramebufferSize(window, &mWidth, &mHeight);
    if (mWidth <= 0 || mHeight <= 0) {  // minimised: nothing to render into
      glfwWaitEventsTimeout(0.1);
      continue;
    }

    const bool tab = glfwGetKey(window, GLFW_KEY_TAB) == GLFW_PRESS;
    const bool f1 = glfwGetKey(window, GLFW_KEY_F1) == GLFW_PRESS;
    if (!ImGui::GetIO().WantCaptureKeyboard) {
      if (tab && !prevTab)
        mRig.mode = mRig.mode == CameraMode::Fly ? CameraMode::Orbit : CameraMode::Fly;
      if (f1 && !prevF1) mShowPanel = !mShowPanel;
      if (glfwGetKey(window, GLFW_KEY_R) == GLFW_PRESS && !mLaunch.script) {
        mRig.reset();
        mDirty = true;
      }
      if (glfwGetKey(window, GLFW_KEY_ESCAPE) == GLFW_PRESS) glfwSetWindowShouldClose(window, 1);
    }
    prevTab = tab;
    prevF1 = f1;
    handleInput(window, seconds);

    // The next frame starts before this one is uploaded: the worker never waits on the display.
    std::optional<FrameResult> finished = mWorker.take();
    const FrameResult* newest = finished ? &*finished : mLast ? &*mLast : nullptr;
    const bool sizeChanged =
        newest && (newest->request.width != mWidth || newest->request.height != mHeight);
    if (!mWorker.busy() &&
        (mLaunch.script || mPanel.continuous || mDirty || sizeChanged || !mPendingDeep.empty()))
      submitNext();
    if (finished) received(std::move(*finished));
    const ViewerSettings before = mPanel.settings;

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    if (mShowPanel) {
      const std::string title = mLaunch.scene->name + " / " + mLaunch.start.name + "###panel";
      save(drawPanel(mPanel, mRig, mLast ? &*mLast : nullptr, mWorker, title));
      if (mPanel.settings != before) mDirty = true;
    }
    ImGui::Render();
    mDisplay->draw(mWidth, mHeight);
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    for (const std::string& path : mWindowShots) {
      writeWindowPng(path, mWidth, mHeight);
      std::printf("wrote %s (the window)\n", path.c_str());
    }
    mWindowShots.clear();
    glfwSwapBuffers(window);
    if (mLaunch.exit && total > 0 && mShown >= total) break;
  }
  summary();
  if (mLaunch.script && mShown < total) {
    std::fprintf(stderr, "view: the window closed at frame %d of the script's %d\n", mShown, total);
    return 1;
  }
  return mLaunch.script && mFailures > 0 ? 1 : 0;
}

// Torn down in reverse: the viewer's GL objects while the context is current, then ImGui, then
// the window.
struct WindowSession {
  GLFWwindow* window = nullptr;
  ~WindowSession() {
    if (window) glfwDestroyWindow(window);
  }
};
struct ImGuiSession {
  explicit ImGuiSession(GLFWwindow* window) {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini in the working directory
    ImGui::StyleColorsDark();
    ImGui_ImplGlfw_InitForOpenGL(window, true);
    ImGui_ImplOpenGL3_Init("#version 450 core");
  }
  ~ImGuiSession() {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
  }
};

}  // namespace

int runViewer(const ViewerLaunch& launch) {
  GlfwSession glfw;
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  const std::string title = "deepimage view: " + launch.scene->name + " " + launch.start.name;
  WindowSession window{
      glfwCreateWindow(launch.width, launch.height, title.c_str(), nullptr, nullptr)};
  if (!window.window)
    throw Error(
        "deepimage view: no OpenGL 4.5 core context on this display (GLFW could not "
        "create the window)");
  glfwMakeContextCurrent(window.window);
  glfwSwapInterval(launch.frames > 0 || launch.script ? 0 : 1);
  ImGuiSession imgui(window.window);
  Viewer viewer(launch);
  return viewer.run(window.window);
}

}  // namespace deepimage::viewer
