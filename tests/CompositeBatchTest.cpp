// CompositeBatch against overStep, one fragment after another: bit for bit, on every SIMD
// target this build has and this CPU runs, for empty to long lists (past kMaxSteps, which
// add() blends at once), partial and full batches, in any order in memory, and keys
// overwritten as soon as add() returns (it decodes them then).
#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <algorithm>
#include <cstring>
#include <vector>

#include "TestScenes.h"
#include "deepimage/Composite.h"
#include "resolve/CompositeBatch.h"

namespace deepimage::test {
namespace {

glm::vec4 overOneByOne(const uint64_t* keys, uint32_t n, glm::vec4 background) {
  glm::vec4 c = background;
  for (uint32_t i = n; i-- > 0;) c = overStep(c, uint32_t(keys[i]));
  return c;
}

bool sameBits(const glm::vec4& a, const glm::vec4& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(CompositeBatch, EqualsOverStepOnEveryTarget) {
  const std::vector<int64_t> targets = hwy::SupportedAndGeneratedTargets();
  ASSERT_FALSE(targets.empty());
  const uint32_t lengths[] = {0,  1,  2,  3,  7,  15,  16,  17,
                              31, 32, 33, 64, 65, 100, 500, resolve::CompositeBatch::kMaxSteps + 1};
  for (int64_t target : targets) {
    SCOPED_TRACE(hwy::TargetName(target));
    hwy::SetSupportedTargetsForTest(target);
    TestRandom rng(21);
    for (int trial = 0; trial < 200; ++trial) {
      const int pixels = 1 + int(rng.next() % 40);
      std::vector<uint32_t> counts(pixels);
      std::vector<size_t> starts(pixels);
      std::vector<uint64_t> keys;
      for (int p = 0; p < pixels; ++p) {
        counts[p] = rng.next() % 3 == 0 ? lengths[rng.next() % std::size(lengths)]
                                        : uint32_t(rng.next() % 40);
        keys.resize(keys.size() + rng.next() % 3);  // gaps between lists
        starts[p] = keys.size();
        for (uint32_t i = 0; i < counts[p]; ++i) {
          // Every alpha from 0 to 255 turns up, the high bit set included.
          uint64_t key = rng.next();
          if (rng.next() % 8 == 0)
            key = (key & ~uint64_t(0xff000000)) | (rng.next() % 2 ? 0xff000000 : 0);
          keys.push_back(key);
        }
      }
      const glm::vec4 background(rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0, 1),
                                 rng.uniform(0, 1));
      // Every third trial adds the pixels last to first: later lanes' lists lie before the
      // first lane's.
      const bool backwards = trial % 3 == 2;
      std::vector<glm::vec4> out(pixels, glm::vec4(-1.0f));
      {
        resolve::CompositeBatch batch(background);
        std::vector<uint64_t> copy;
        for (int q = 0; q < pixels; ++q) {
          const int p = backwards ? pixels - 1 - q : q;
          copy.assign(keys.begin() + starts[p], keys.begin() + starts[p] + counts[p]);
          batch.add(copy.data(), counts[p], &out[p]);
          std::fill(copy.begin(), copy.end(), ~uint64_t(0));  // the batch must not read them now
          if (rng.next() % 11 == 0) batch.flush();
        }
      }
      for (int p = 0; p < pixels; ++p)
        ASSERT_TRUE(sameBits(out[p], overOneByOne(keys.data() + starts[p], counts[p], background)))
            << "trial " << trial << " pixel " << p << " of " << pixels << ", " << counts[p]
            << " keys";
    }
  }
  hwy::SetSupportedTargetsForTest(0);  // back to what the CPU supports
}

// Batches reuse their thread's rows: a later batch over rows a longer list left behind, and
// two batches alive at once on one thread, each blend only their own lists.
TEST(CompositeBatch, BatchesOnOneThreadKeepTheirListsApart) {
  TestRandom rng(5);
  auto list = [&](uint32_t n) {
    std::vector<uint64_t> keys(n);
    for (uint64_t& k : keys) k = rng.next();
    return keys;
  };
  const glm::vec4 background(0.25f, 0.5f, 0.75f, 1.0f);
  const std::vector<uint64_t> longList = list(300), a = list(3), b = list(5), c = list(7);
  glm::vec4 out[4];
  {
    resolve::CompositeBatch first(background);
    first.add(longList.data(), 300, &out[0]);
  }
  {
    resolve::CompositeBatch outer(background);
    outer.add(a.data(), 3, &out[1]);
    {
      resolve::CompositeBatch inner(background);
      inner.add(b.data(), 5, &out[2]);
    }
    outer.add(c.data(), 7, &out[3]);
  }
  EXPECT_TRUE(sameBits(out[0], overOneByOne(longList.data(), 300, background)));
  EXPECT_TRUE(sameBits(out[1], overOneByOne(a.data(), 3, background)));
  EXPECT_TRUE(sameBits(out[2], overOneByOne(b.data(), 5, background)));
  EXPECT_TRUE(sameBits(out[3], overOneByOne(c.data(), 7, background)));
}

}  // namespace
}  // namespace deepimage::test
