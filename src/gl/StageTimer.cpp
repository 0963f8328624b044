#include "gl/StageTimer.h"

#include <epoxy/gl.h>

#include "lfb/LfbBase.h"

namespace deepimage::gl {
namespace {

class QueryTimer final : public StageTimer {
 public:
  ~QueryTimer() override {
    if (!mPool.empty()) glDeleteQueries(GLsizei(mPool.size()), mPool.data());
  }
  void begin(std::vector<StageTime>& out, std::string name) override {
    out.push_back({std::move(name), 0.0});
    mPending.push_back({&out, out.size() - 1, query(), 0});
    glQueryCounter(mPending.back().begin, GL_TIMESTAMP);
  }
  void end() override {
    Pending& p = mPending.back();
    p.end = query();
    glQueryCounter(p.end, GL_TIMESTAMP);
  }
  void resolve() override {
    for (const Pending& p : mPending) {
      GLuint64 t0 = 0, t1 = 0;
      glGetQueryObjectui64v(p.begin, GL_QUERY_RESULT, &t0);
      glGetQueryObjectui64v(p.end, GL_QUERY_RESULT, &t1);
      (*p.stages)[p.index].ms += t1 > t0 ? double(t1 - t0) * 1e-6 : 0.0;
    }
    mPending.clear();
    mUsed = 0;
  }

 private:
  GLuint query() {
    if (mUsed == mPool.size()) {
      GLuint q;
      glGenQueries(1, &q);
      mPool.push_back(q);
    }
    return mPool[mUsed++];
  }
  struct Pending {
    std::vector<StageTime>* stages;
    size_t index;
    GLuint begin, end;
  };
  std::vector<GLuint> mPool;  // reused frame after frame
  size_t mUsed = 0;
  std::vector<Pending> mPending;
};

class FinishTimer final : public StageTimer {
 public:
  void begin(std::vector<StageTime>& out, std::string name) override {
    out.push_back({std::move(name), 0.0});
    mStages = &out;
    mIndex = out.size() - 1;
    glFinish();
    mStart = lfb::Clock::now();
  }
  void end() override {
    glFinish();
    (*mStages)[mIndex].ms += lfb::msSince(mStart);
  }
  void resolve() override {}

 private:
  std::vector<StageTime>* mStages = nullptr;
  size_t mIndex = 0;
  lfb::Clock::time_point mStart;
};

}  // namespace

std::unique_ptr<StageTimer> makeStageTimer(StageTiming timing) {
  if (timing == StageTiming::Finish) return std::make_unique<FinishTimer>();
  return std::make_unique<QueryTimer>();
}

StageTiming stageTimingFor(const std::string& renderer) {
  for (const char* software : {"llvmpipe", "softpipe", "swrast"})
    if (renderer.find(software) != std::string::npos) return StageTiming::Finish;
  return StageTiming::TimerQueries;
}

}  // namespace deepimage::gl
