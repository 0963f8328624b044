// The same render twice, and with 1, 2, 3 or 8 threads (really that many, beyond the cores), is
// bit-identical: the same fragments in the same per-pixel order, and the same resolved image;
// through an LFB and a technique, the same fragments once sorted and the same image.
#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cstdio>
#include <mutex>
#include <set>
#include <thread>

#include "TestScenes.h"
#include "deepimage/Lfb.h"
#include "deepimage/ReferenceResolve.h"
#include "deepimage/Technique.h"

namespace deepimage::test {
namespace {

// Overlapping random triangles in a perspective view, many of them crossing the near plane.
Scene triangleSoup(int count, uint64_t seed) {
  TestRandom rng(seed);
  std::vector<glm::vec3> pos;
  std::vector<uint32_t> idx;
  Scene s;
  for (int i = 0; i < count; ++i) {
    const glm::vec3 c(rng.uniform(-3, 3), rng.uniform(-2, 2), rng.uniform(-8, 2));
    for (int k = 0; k < 3; ++k) {
      pos.push_back(c + glm::vec3(rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-2, 2)));
      idx.push_back(uint32_t(pos.size() - 1));
    }
  }
  s = triangleScene(pos, idx);
  // Several materials with different colours and alphas.
  s.materials.clear();
  for (int m = 0; m < 4; ++m)
    s.materials.push_back(Material{
        "m",
        glm::vec4(rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0.2f, 0.8f)),
        1.0f, -1});
  Mesh whole = s.meshes[0];
  s.meshes.clear();
  s.instances.clear();
  // Split into one mesh per material so instances interleave.
  for (uint32_t m = 0; m < 4; ++m) {
    Mesh part = whole;
    part.indices.clear();
    for (size_t t = m; t < whole.triangleCount(); t += 4)
      part.indices.insert(part.indices.end(), whole.indices.begin() + std::ptrdiff_t(3 * t),
                          whole.indices.begin() + std::ptrdiff_t(3 * t + 3));
    part.material = m;
    s.meshes.push_back(part);
    s.instances.push_back(Instance{m, glm::mat4(1.0f), std::nullopt});
  }
  return s;
}

View soupView() {
  View v;
  v.camera.eye = glm::vec3(0, 0, 4);
  v.camera.target = glm::vec3(0, 0, -3);
  v.camera.nearPlane = 0.5f;
  v.camera.farPlane = 30.0f;
  return v;
}

constexpr int kThreadCounts[] = {1, 2, 3, 8};

// TBB caps every arena at max_allowed_parallelism, by default the core count: without this a
// run "with 8 threads" on a 2-core machine runs on 2. Raised, 3 and 8 are what they say.
class ThreadsBeyondTheCores {
 public:
  ThreadsBeyondTheCores()
      : mAllow(tbb::global_control::max_allowed_parallelism, size_t(kThreadCounts[3])) {}
  static size_t allowed() {
    return tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
  }

 private:
  tbb::global_control mAllow;
};

// How many threads an arena of `threads` really runs work on (each task waits for the others
// a moment, so idle workers join in).
size_t threadsSeen(int threads) {
  std::mutex m;
  std::set<std::thread::id> seen;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    tbb::parallel_for(0, 64 * threads, [&](int) {
      {
        std::lock_guard lock(m);
        seen.insert(std::this_thread::get_id());
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    });
  });
  return seen.size();
}

TEST(Determinism, ThreadCountsAreNotCappedAtTheCores) {
  const ThreadsBeyondTheCores allow;
  ASSERT_GE(ThreadsBeyondTheCores::allowed(), size_t(kThreadCounts[3]));
  for (int threads : kThreadCounts) {
    const size_t seen = threadsSeen(threads);
    std::printf("  an arena of %d threads ran on %zu (%u cores)\n", threads, seen,
                std::thread::hardware_concurrency());
    EXPECT_LE(seen, size_t(threads));
    if (threads > 1) {
      EXPECT_GT(seen, 1u) << threads;
    }
  }
}

TEST(Determinism, SameImageForAnyThreadCountAndRun) {
  const ThreadsBeyondTheCores allow;
  const Scene s = triangleSoup(3000, 5);
  const View v = soupView();
  const int w = 160, h = 120;
  const DeepImage reference = captureAll(s, v, w, h, 1, Shading::Lit);
  ASSERT_GT(reference.fragmentCount(), 100000u);
  const Image refImage = referenceResolve(reference, glm::vec4(0, 0, 0, 1));
  for (int threads : kThreadCounts) {
    const DeepImage deep = captureAll(s, v, w, h, threads, Shading::Lit);
    ASSERT_EQ(deep.offsets(), reference.offsets()) << threads;
    ASSERT_TRUE(deep.fragments() == reference.fragments()) << threads;
    const Image image = referenceResolve(deep, glm::vec4(0, 0, 0, 1));
    ASSERT_TRUE(image.pixels == refImage.pixels) << threads;
  }
}

// Through the LFBs whose storage order depends on which thread got there first (linked lists
// and pages, atomic counters), and a technique resolving with as many threads: the same
// fragments once sorted, and the same image as the reference.
TEST(Determinism, LfbAndTechniqueGiveTheSameImageForAnyThreadCount) {
  const ThreadsBeyondTheCores allow;
  const Scene s = triangleSoup(3000, 5);
  const View v = soupView();
  const int w = 160, h = 120;
  DeepImage reference = captureAll(s, v, w, h, 1, Shading::Lit);
  const Image refImage = referenceResolve(reference, glm::vec4(0, 0, 0, 1));
  reference.sortPixels();
  for (LfbLayout layout : {LfbLayout::LinkedLists, LfbLayout::LinkedPages, LfbLayout::Coalesced})
    for (int threads : kThreadCounts) {
      SCOPED_TRACE(std::string(toString(layout)) + ", " + std::to_string(threads) + " threads");
      const auto lfb = makeLfb(layout);
      RasterOptions raster;
      raster.width = w;
      raster.height = h;
      raster.threads = threads;
      raster.shading = Shading::Lit;
      captureLfb(*lfb, s, v, raster);
      DeepImage deep = lfb->toDeepImage();
      deep.sortPixels();
      ASSERT_EQ(deep.offsets(), reference.offsets());
      ASSERT_TRUE(deep.fragments() == reference.fragments());
      ResolveOptions ro;
      ro.technique = parseTechnique("BMA-RBS-L");
      ro.threads = threads;
      ASSERT_TRUE(resolveLfb(*lfb, glm::vec4(0, 0, 0, 1), ro).pixels == refImage.pixels);
    }
}

}  // namespace
}  // namespace deepimage::test
