// The viewer's parts that need no window (apps/deepimage/viewer): settings, cameras, scripts,
// and the frame worker, whose frames must be the backend's own to the bit.
#include <gtest/gtest.h>

#include <atomic>
#include <fstream>

#include "CameraRig.h"
#include "FrameWorker.h"
#include "ViewerScript.h"
#include "ViewerSettings.h"
#include "deepimage/Error.h"
#include "deepimage/SceneLibrary.h"
#include "util/ImageCompare.h"

namespace deepimage::viewer {
namespace {

Scene tori() {
  return makeLibraryScene("tori", DataPaths::fromEnvironment());
}

std::filesystem::path writeScript(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("deepimage-viewer-" + std::to_string(getpid()) + "-" + name + ".json");
  std::ofstream(path) << text;
  return path;
}

std::string scriptError(const std::string& text, const Scene& scene) {
  const auto path = writeScript("bad", text);
  try {
    readViewerScript(path, scene, scene.views[0].camera);
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;  // names the file
    return what;
  }
  ADD_FAILURE() << "no error for " << text;
  return "";
}

TEST(ViewerSettings, MapToTheFrameOptionsRenderWouldUse) {
  ViewerSettings s;
  setSetting(s, "lfb", "linked-pages");
  setSetting(s, "technique", "BASE-IS");
  setSetting(s, "presort", "true");
  setSetting(s, "max_frags", "12");
  setSetting(s, "shading", "normal");
  setSetting(s, "composite", "under");
  setSetting(s, "threads", "3");
  const FrameOptions f = frameOptions(s, 64, 32);
  EXPECT_EQ(f.width, 64);
  EXPECT_EQ(f.height, 32);
  EXPECT_EQ(f.layout, LfbLayout::LinkedPages);
  EXPECT_EQ(f.resolve.technique.name(), "BASE-IS+PRESORT");
  EXPECT_EQ(f.resolve.maxFrags, 12u);
  EXPECT_EQ(f.shading, Shading::Normal);
  EXPECT_EQ(f.resolve.op, CompositeOperator::Under);
  EXPECT_EQ(f.threads, 3);
  EXPECT_TRUE(f.readCounts);
}

TEST(ViewerSettings, RefuseUnknownNamesAndValues) {
  ViewerSettings s;
  EXPECT_THROW(setSetting(s, "lfb", "linked-trees"), Error);
  EXPECT_THROW(setSetting(s, "technique", "BMA-XYZ"), Error);
  EXPECT_THROW(setSetting(s, "presort", "maybe"), Error);
  EXPECT_THROW(setSetting(s, "max_frags", "-1"), Error);
  EXPECT_THROW(setSetting(s, "backend", "embree"), Error);  // no LFB: not in the viewer
  EXPECT_THROW(setSetting(s, "colour", "red"), Error);
  EXPECT_EQ(s, ViewerSettings{});  // nothing half-set
}

TEST(ViewerCamera, FlyMovesEyeAndTargetTogetherAlongTheView) {
  Camera c;
  c.eye = {0, 0, 5};
  c.target = {0, 0, 0};
  CameraRig rig(c);
  CameraMotion m;
  m.move = {0, 0, 1};
  m.seconds = 1.0f;
  ASSERT_TRUE(rig.apply(m));
  const float step = rig.unitsPerSecond();
  EXPECT_NEAR(rig.camera().eye.z, 5.0f - step, 1e-5f);
  EXPECT_NEAR(rig.camera().target.z, -step, 1e-5f);
  EXPECT_EQ(rig.camera().up, c.up);
  EXPECT_EQ(rig.camera().nearPlane, c.nearPlane);
  // A turn about up keeps the eye and the distance to the target.
  CameraMotion turn;
  turn.turn = {0.3f, 0.0f};
  const glm::vec3 eye = rig.camera().eye;
  ASSERT_TRUE(rig.apply(turn));
  EXPECT_EQ(rig.camera().eye, eye);
  EXPECT_NEAR(glm::length(rig.camera().target - eye), 5.0f, 1e-4f);
  EXPECT_GT(std::abs(rig.camera().target.x), 1.0f);
}

TEST(ViewerCamera, OrbitKeepsTheTargetAndPitchStopsShortOfUp) {
  Camera c;
  c.eye = {0, 0, 5};
  CameraRig rig(c);
  rig.mode = CameraMode::Orbit;
  CameraMotion m;
  m.turn = {0.5f, 10.0f};  // far past the pole
  ASSERT_TRUE(rig.apply(m));
  EXPECT_EQ(rig.camera().target, c.target);
  EXPECT_NEAR(glm::length(rig.camera().eye - c.target), 5.0f, 1e-4f);
  const glm::vec3 dir = glm::normalize(rig.camera().target - rig.camera().eye);
  EXPECT_LT(std::abs(glm::dot(dir, c.up)), 0.9999f);
  CameraMotion zoom;
  zoom.zoom = 1.0f;
  rig.apply(zoom);
  EXPECT_NEAR(glm::length(rig.camera().eye - c.target), 4.5f, 1e-4f);
  rig.reset();
  EXPECT_EQ(rig.camera().eye, c.eye);
  // From the start (away from the pole) D swings the eye around the target at its distance.
  CameraMotion keys;
  keys.move = {1, 0, 0};
  keys.seconds = 0.5f;
  const glm::vec3 before = rig.camera().eye;
  ASSERT_TRUE(rig.apply(keys));
  EXPECT_NEAR(glm::length(rig.camera().eye - c.target), 5.0f, 1e-4f);
  EXPECT_GT(glm::distance(rig.camera().eye, before), 1.0f);
}

TEST(ViewerScript, ReadsKeyframesAndInterpolatesCameras) {
  const Scene scene = tori();
  const auto path = writeScript("good", R"({"keyframes": [
      {"frame": 0, "view": "front", "set": {"technique": "BASE-IS", "lfb": "linked-lists"},
       "screenshot": "a.png"},
      {"frame": 4, "view": "front", "camera": {"eye": [1.5, 2.5, 4.0], "fov": 40},
       "set": {"presort": true, "max_frags": 8}, "deep_out": "d.exr", "save_view": "v.json"}]})");
  const ViewerScript s = readViewerScript(path, scene, scene.views[0].camera);
  ASSERT_EQ(s.keyframes.size(), 2u);
  EXPECT_EQ(s.frames, 5);
  const Camera front = scene.findView("front")->camera;
  EXPECT_EQ(s.cameraAt(0, scene.views[0].camera).eye, front.eye);
  const Camera end = s.cameraAt(4, front);
  EXPECT_EQ(end.eye, glm::vec3(1.5f, 2.5f, 4.0f));
  EXPECT_EQ(end.target, front.target);  // the view's, changed only where the camera says
  EXPECT_EQ(end.fovYDegrees, 40.0f);
  const Camera mid = s.cameraAt(2, front);
  EXPECT_NEAR(mid.eye.x, 0.5f * (front.eye.x + 1.5f), 1e-5f);
  EXPECT_EQ(s.keyframes[1].set.size(), 2u);
  EXPECT_EQ(s.outputs(), (std::vector<std::string>{"a.png", "d.exr", "v.json"}));
}

TEST(ViewerScript, NamesTheFileAndTheProblem) {
  const Scene scene = tori();
  EXPECT_NE(scriptError("[1, 2]", scene).find("keyframes"), std::string::npos);
  EXPECT_NE(
      scriptError("{\"keyframes\": [{\"frame\": 2}, {\"frame\": 2}]}", scene).find("increase"),
      std::string::npos);
  EXPECT_NE(scriptError("{\"keyframes\": [{\"frame\": 0, \"view\": \"nope\"}]}", scene)
                .find("no view 'nope'"),
            std::string::npos);
  EXPECT_NE(
      scriptError("{\"keyframes\": [{\"frame\": 0, \"set\": {\"technique\": \"XYZ\"}}]}", scene)
          .find("keyframes[0].set"),
      std::string::npos);
  EXPECT_NE(scriptError("{\"keyframes\": [{\"frame\": 0, \"camera\": {\"eye\": [0, 0]}}]}", scene)
                .find("3 numbers"),
            std::string::npos);
  EXPECT_NE(scriptError("{\"keyframes\": [{\"frame\": 0, \"zoom\": 2}]}", scene).find("zoom"),
            std::string::npos);
  EXPECT_NE(scriptError("{\"keyframes\": [", scene).find("JSON"), std::string::npos);
  EXPECT_NE(scriptError("{\"keyframes\": [{\"frame\": 0, \"window_size\": [0, 5]}]}", scene)
                .find("[width, height]"),
            std::string::npos);
}

// The worker's frame is the backend's: the same capture and resolve, the same pixels.
TEST(ViewerFrameWorker, FramesAreTheBackendsToTheBit) {
  const Scene scene = tori();
  FrameRequest request;
  request.settings.layout = "linked-lists";
  request.settings.technique = "BASE-IS";
  request.settings.overlay = true;
  request.camera = scene.findView("front")->camera;
  request.width = 48;
  request.height = 32;
  std::atomic<int> woken{0};
  FrameWorker worker(scene, [&woken] { ++woken; });
  worker.submit(request);
  // The caller never waits for the frame: it is in flight, a second one is refused, and
  // nothing is there to take until the worker says so.
  EXPECT_TRUE(worker.busy());
  EXPECT_THROW(worker.submit(request), Error);
  std::optional<FrameResult> r;
  while (!(r = worker.take())) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ASSERT_EQ(r->error, "");
  EXPECT_EQ(woken.load(), 1);
  EXPECT_FALSE(worker.take());  // taken once

  const FrameOptions options = frameOptions(request.settings, 48, 32);
  const std::unique_ptr<Backend> backend = makeBackend(BackendKind::Cpu);
  Frame frame;
  backend->capture(scene, *scene.findView("front"), options, frame);
  backend->resolve(scene.background, options, frame);
  const util::PixelAgreement a = util::pixelAgreement(frame.image, r->frame.image, 0.0f);
  EXPECT_EQ(a.identical, a.pixels);
  EXPECT_EQ(a.pixels, 48u * 32u);
  EXPECT_EQ(r->frame.counts, frame.counts);
  uint32_t peak = 0;
  for (uint32_t n : frame.counts) peak = std::max(peak, n);
  EXPECT_EQ(r->peakDepth, peak);
  EXPECT_GT(peak, 1u);
  EXPECT_EQ(r->overlay.width, 48);  // the false colour came with it
  ASSERT_FALSE(r->stages.empty());
  EXPECT_EQ(r->stages.front().first, backend->stageLabel(frame.stages.front()));

  // A frame the backend refuses is a message, not a crash, and the worker goes on.
  FrameRequest bad = request;
  bad.width = kMaxImageSide + 1;
  worker.submit(bad);
  while (!(r = worker.take())) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_NE(r->error.find("out of range"), std::string::npos) << r->error;
  worker.submit(request);
  while (!(r = worker.take())) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  EXPECT_EQ(r->error, "");
  EXPECT_EQ(util::pixelAgreement(frame.image, r->frame.image, 0.0f).identical, 48u * 32u);
}

}  // namespace
}  // namespace deepimage::viewer
