// The OpenGL backend's frame: capture (zero tables, count render, prefix sums on the GPU,
// allocate, main render; linked layouts render again when their prediction was short), then
// the resolve, then glReadPixels. The resolve's BASE is one program sized for the peak; BMA as
// fragment shaders is a stencil mask per depth-complexity interval, then one program per
// interval under a stencil EQUAL test; BMA as compute shaders bins the pixels by interval, then
// dispatches one program per interval over its list.
#include "deepimage/GlRenderer.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <glm/gtc/type_ptr.hpp>
#include <map>

#include "deepimage/Error.h"
#include "deepimage/Srgb.h"
#include "gl/EglContext.h"
#include "gl/ProgramCache.h"
#include "gl/RegisterSortGenerator.h"
#include "gl/shaders/GlShared.h"
#include "lfb/LayoutMemory.h"
#include "lfb/LfbBase.h"
#include "lfb/TilesIndex.h"
#include "raster/TriangleSetup.h"

namespace deepimage {
namespace {

using Clock = std::chrono::steady_clock;
using gl::CountSummary;
using gl::ProgramDesc;
using gl::ShaderDefines;

std::string hex(GLenum e) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%04x", unsigned(e));
  return buf;
}

// The start of a stage timed on the CPU that reads results back: after the GPU has finished
// what came before, so the stage does not absorb the GPU time of stages that timer queries
// already measure.
Clock::time_point afterGpu() {
  glFinish();
  return Clock::now();
}

double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

constexpr uint32_t kNull = LFB_NULL;
constexpr uint32_t kScanBlock = 1024;

// A buffer that grows to what a frame needs and is kept across frames.
struct Buffer {
  GLuint id = 0;
  uint64_t bytes = 0;
  Buffer() = default;
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;
  // Returns true when it had to reallocate.
  bool ensure(uint64_t need) {
    need = std::max<uint64_t>(need, 16);
    if (id && bytes >= need) return false;
    if (id) glDeleteBuffers(1, &id);
    glCreateBuffers(1, &id);
    glNamedBufferData(id, GLsizeiptr(need), nullptr, GL_DYNAMIC_COPY);
    if (glGetError() == GL_OUT_OF_MEMORY) {
      glDeleteBuffers(1, &id);
      id = 0;
      bytes = 0;
      throw Error("the GPU cannot allocate " + std::to_string(need >> 20) + " MiB");
    }
    bytes = need;
    return true;
  }
  void fill(uint32_t value, uint64_t size) {
    glClearNamedBufferSubData(id, GL_R32UI, 0, GLsizeiptr(size), GL_RED_INTEGER, GL_UNSIGNED_INT,
                              &value);
  }
  ~Buffer() {
    if (id) glDeleteBuffers(1, &id);
  }
};

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ebo = 0;
  GLsizei count = 0;
  bool indexed = true;
  bool flat = false;  // normals are face normals in object space
};

struct GpuScene {
  const Scene* scene = nullptr;
  std::string name;
  size_t triangles = 0;
  std::vector<GpuMesh> meshes;
  std::vector<int> textureLevels;  // per texture: index of its level 0 in the level table
  GLuint texels = 0, levels = 0;
  void release() {
    for (GpuMesh& m : meshes) {
      glDeleteVertexArrays(1, &m.vao);
      glDeleteBuffers(1, &m.vbo);
      if (m.ebo) glDeleteBuffers(1, &m.ebo);
    }
    if (texels) glDeleteBuffers(1, &texels);
    if (levels) glDeleteBuffers(1, &levels);
    texels = levels = 0;
    meshes.clear();
    textureLevels.clear();
    scene = nullptr;
  }
};

// Stage times from pairs of GL_TIMESTAMP queries (GPU time between the stage's first and last
// command); work done on the CPU (allocation, read-back) is measured there. Resolved at the end
// of a frame, so the GPU never waits on the CPU mid-frame. A software renderer (llvmpipe)
// defers its draws to a flush yet stamps queries as they are submitted, so there each stage is
// timed on the CPU clock between two glFinish calls instead ("synchronous").
class StageTimer {
 public:
  ~StageTimer() {
    if (!mPool.empty()) glDeleteQueries(GLsizei(mPool.size()), mPool.data());
  }
  void setSynchronous(bool sync) { mSync = sync; }
  bool synchronous() const { return mSync; }
  void begin(std::vector<StageTime>& out, std::string name) {
    out.push_back({std::move(name), 0.0});
    mPending.push_back({&out, out.size() - 1, 0, 0, {}});
    if (mSync) {
      glFinish();
      mPending.back().start = Clock::now();
      return;
    }
    mPending.back().begin = query();
    glQueryCounter(mPending.back().begin, GL_TIMESTAMP);
  }
  void end() {
    Pending& p = mPending.back();
    if (mSync) {
      glFinish();
      (*p.stages)[p.index].ms += msSince(p.start);
      return;
    }
    p.end = query();
    glQueryCounter(p.end, GL_TIMESTAMP);
  }
  // Waits for the queries and writes their times.
  void resolve() {
    for (const Pending& p : mPending) {
      if (mSync) continue;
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
    Clock::time_point start;
  };
  std::vector<GLuint> mPool;
  size_t mUsed = 0;
  std::vector<Pending> mPending;
  bool mSync = false;
};

// SORT's value (GlShared.h ties SORT_* to SortKind).
int sortDefine(SortKind s) {
  switch (s) {
    case SortKind::Insertion:
    case SortKind::InsertionMerge:
    case SortKind::RegisterBlockLocal:
    case SortKind::RegisterBlockGlobal: return int(s);
    case SortKind::Std: break;
    case SortKind::Vq: throw Error("the GL backend has no BASE-VQ technique (vqsort is CPU only)");
  }
  throw Error("the GL backend has no REFERENCE technique (std::sort is CPU only)");
}

// Dispatches `groups` work groups of a 1-D compute shader (one that indexes through
// dispatch.glsl), spread over x and y: GL promises only 65535 groups along each axis.
void dispatchLinear(uint64_t groups) {
  constexpr uint64_t kMaxAxis = 65535;
  if (groups == 0) return;
  const uint64_t x = std::min(groups, kMaxAxis);
  const uint64_t y = (groups + x - 1) / x;
  if (y > kMaxAxis) throw Error("a compute dispatch of " + std::to_string(groups) + " groups");
  glDispatchCompute(GLuint(x), GLuint(y), 1);
}

// Entries of the count buffer: a count per pixel, or for the coalesced LFB per tiled pixel,
// padded to whole blocks of 32.
uint64_t countSlotsOf(LfbLayout layout, int w, int h) {
  return layout == LfbLayout::Coalesced ? lfb::coalescedCountSlots(w, h)
                                        : uint64_t(w) * uint64_t(h);
}

bool twoPass(LfbLayout l) {
  return l == LfbLayout::Linearized || l == LfbLayout::Coalesced;
}
bool addressable(LfbLayout l) {
  return l == LfbLayout::BruteForce || l == LfbLayout::Linearized || l == LfbLayout::Coalesced;
}

}  // namespace

const char* toString(GlResolveStage stage) {
  return stage == GlResolveStage::Compute ? "compute" : "fragment";
}

GlResolveStage parseGlResolveStage(const std::string& name) {
  if (name == "fragment") return GlResolveStage::Fragment;
  if (name == "compute") return GlResolveStage::Compute;
  throw Error("GL resolve stage '" + name + "': fragment or compute");
}

void checkGlSupport(LfbLayout layout, const ResolveOptions& resolve) {
  const Technique& t = resolve.technique;
  if (t.sort == SortKind::Std)
    throw Error("the GL backend has no REFERENCE technique (std::sort per pixel is CPU only)");
  if (t.sort == SortKind::Vq)
    throw Error("the GL backend has no BASE-VQ technique (Highway's vqsort is CPU only)");
  if (resolve.earlyExitVisibility > 0.0f && resolve.op == CompositeOperator::Over)
    throw Error("early exit needs front-to-back compositing (under); over runs back to front");
  if (resolve.earlyExitVisibility < 0.0f || resolve.earlyExitVisibility >= 1.0f)
    throw Error("early-exit visibility must be in [0, 1)");
  if (t.sort == SortKind::RegisterBlockGlobal) {
    if (!addressable(layout))
      throw Error(std::string("RBS-G on the GL backend sorts lists in place and needs a layout "
                              "with addressable lists (brute-force, linearized, coalesced), not ") +
                  toString(layout));
    if (resolve.maxFrags)
      throw Error(
          "RBS-G on the GL backend sorts whole lists in place: --max-frags is not "
          "supported with it");
  }
}

struct GlRenderer::Impl {
  gl::EglContext context;
  gl::ProgramCache programs{makeLibrary()};
  GpuScene scene;
  Buffer counts, data, offsets, next, locks, allocator, blockMax;
  Buffer presortOffsets, presortKeys, presortPerm, presortStats;
  Buffer intervalPixels, intervalCursors;  // the compute BMA's pixel lists by interval
  Buffer summary;                          // count_summary.comp's
  // The last capture: its size and layout (the LFB on the GPU is its), and its counts'
  // summary without a cap.
  int capturedWidth = 0, capturedHeight = 0;
  LfbLayout capturedLayout = LfbLayout::Linearized;
  CountSummary captured{};
  // One per level of the recursive prefix sum: 1024^6 elements is beyond any frame.
  std::array<Buffer, 6> scanSums;
  GLuint fbo = 0, colour = 0, stencil = 0;
  int fboWidth = 0, fboHeight = 0;
  GLuint emptyVao = 0;
  GLuint srgbTables = 0;  // Srgb.h's decode and threshold tables, srgb.glsl's uniform block 0
  StageTimer timer;
  uint64_t capacity = 0;  // linked lists: nodes; linked pages: pages; kept across frames
  LfbLayout capacityLayout = LfbLayout::Linearized;

  static gl::ShaderLibrary makeLibrary() {
    gl::ShaderLibrary lib;
    lib.set(gl::kRegisterSortFile, gl::generateRegisterSort());
    return lib;
  }

  Impl() {
    glCreateVertexArrays(1, &emptyVao);
    // The CPU's tables as they are, so GL encodes and decodes sRGB to the CPU's bits; bound
    // once, as nothing else uses a uniform block.
    std::array<float, 512> tables;
    std::memcpy(tables.data(), kSrgbDecode, sizeof kSrgbDecode);
    std::memcpy(tables.data() + 256, kSrgbThreshold, sizeof kSrgbThreshold);
    glCreateBuffers(1, &srgbTables);
    glNamedBufferStorage(srgbTables, GLsizeiptr(sizeof tables), tables.data(), 0);
    glBindBufferBase(GL_UNIFORM_BUFFER, BINDING_SRGB_TABLES, srgbTables);
    const std::string& r = context.renderer();
    timer.setSynchronous(r.find("llvmpipe") != std::string::npos ||
                         r.find("softpipe") != std::string::npos ||
                         r.find("swrast") != std::string::npos);
  }
  ~Impl() {
    scene.release();
    if (fbo) glDeleteFramebuffers(1, &fbo);
    if (colour) glDeleteTextures(1, &colour);
    if (stencil) glDeleteRenderbuffers(1, &stencil);
    glDeleteVertexArrays(1, &emptyVao);
    glDeleteBuffers(1, &srgbTables);
  }

  void ensureFramebuffer(int w, int h) {
    if (fbo && fboWidth == w && fboHeight == h) return;
    if (fbo) glDeleteFramebuffers(1, &fbo);
    if (colour) glDeleteTextures(1, &colour);
    if (stencil) glDeleteRenderbuffers(1, &stencil);
    glCreateTextures(GL_TEXTURE_2D, 1, &colour);
    glTextureStorage2D(colour, 1, GL_RGBA32F, w, h);
    glCreateRenderbuffers(1, &stencil);
    glNamedRenderbufferStorage(stencil, GL_DEPTH24_STENCIL8, w, h);
    glCreateFramebuffers(1, &fbo);
    glNamedFramebufferTexture(fbo, GL_COLOR_ATTACHMENT0, colour, 0);
    glNamedFramebufferRenderbuffer(fbo, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, stencil);
    if (glCheckNamedFramebufferStatus(fbo, GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw Error("the GL framebuffer is incomplete");
    fboWidth = w;
    fboHeight = h;
  }

  void upload(const Scene& s) {
    if (scene.scene == &s && scene.name == s.name && scene.triangles == s.triangleCount()) return;
    scene.release();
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
      scene.meshes.push_back(g);
    }
    // Every level of every texture in one buffer of RGBA8 texels, and a table of levels.
    std::vector<uint32_t> texels;
    std::vector<uint32_t> levels;  // offset, width, height, 0 per level
    for (const Texture& t : s.textures) {
      scene.textureLevels.push_back(int(levels.size() / 4));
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
    glCreateBuffers(1, &scene.texels);
    glNamedBufferStorage(scene.texels, GLsizeiptr(texels.size() * 4), texels.data(), 0);
    glCreateBuffers(1, &scene.levels);
    glNamedBufferStorage(scene.levels, GLsizeiptr(levels.size() * 4), levels.data(), 0);
    scene.scene = &s;
    scene.name = s.name;
    scene.triangles = s.triangleCount();
  }

  static ShaderDefines lfbDefines(LfbLayout layout, const LfbOptions& o) {
    ShaderDefines d{{"LFB_LAYOUT", std::to_string(int(layout))}};
    if (layout == LfbLayout::BruteForce)
      d.push_back({"BF_LAYERS", std::to_string(o.bruteForceLayers)});
    if (layout == LfbLayout::LinkedPages) d.push_back({"PAGE_SIZE", std::to_string(o.pageSize)});
    return d;
  }

  GLuint captureProgram(LfbLayout layout, const LfbOptions& o, Shading shading, int pass,
                        bool exact) {
    ProgramDesc p{"capture.vert", "capture.frag", "", lfbDefines(layout, o)};
    if (exact) p.geometry = "capture.geom";
    p.defines.push_back({"EXACT_RASTER", exact ? "1" : "0"});
    // The CPU rasterizer's sub-pixel grid, which the exact capture snaps to as it does.
    p.defines.push_back({"SUBPIXEL", std::to_string(raster::kSubPixel)});
    p.defines.push_back({"LFB_PASS", std::to_string(pass)});
    p.defines.push_back({"SHADING", std::to_string(int(shading))});
    return programs.get(p);
  }

  // The resolve's program: a full-screen fragment shader, or a compute shader over the image
  // (list: over one BMA interval's list of pixels).
  GLuint resolveProgram(LfbLayout layout, const LfbOptions& o, const ResolveOptions& r,
                        uint32_t maxFrags, GlResolveStage stage, bool list) {
    ProgramDesc p;
    if (stage == GlResolveStage::Compute)
      p.compute = "resolve.comp";
    else
      p.vertex = "fullscreen.vert", p.fragment = "resolve.frag";
    p.defines = lfbDefines(layout, o);
    if (stage == GlResolveStage::Compute) p.defines.push_back({"BMA_LIST", list ? "1" : "0"});
    p.defines.push_back({"SORT", std::to_string(sortDefine(r.technique.sort))});
    p.defines.push_back({"MAX_FRAGS", std::to_string(maxFrags)});
    p.defines.push_back(
        {"RS_BLOCK", std::to_string(std::min<uint32_t>(32, std::bit_ceil(maxFrags)))});
    p.defines.push_back({"COMPOSITE", r.op == CompositeOperator::Over ? "0" : "1"});
    p.defines.push_back({"PRESORT", r.technique.presort ? "1" : "0"});
    return programs.get(p);
  }

  GLuint maskProgram(LfbLayout layout, const LfbOptions& o) {
    return programs.get({"fullscreen.vert", "bma_mask.frag", "", lfbDefines(layout, o)});
  }

  GLuint computeProgram(const std::string& file, ShaderDefines defines = {}) {
    return programs.get({"", "", file, std::move(defines)});
  }

  // Reduces the last capture's counts on the GPU (count_summary.comp) with MAX_FRAGS = cap.
  CountSummary summarize(LfbLayout layout, const LfbOptions& lo, int w, int h, uint32_t cap) {
    summary.ensure(sizeof(CountSummary));
    summary.fill(0, sizeof(CountSummary));
    const GLuint program = computeProgram("count_summary.comp", lfbDefines(layout, lo));
    setLfbUniforms(program, w, h, capacity);
    glProgramUniform1ui(program, glGetUniformLocation(program, "uMaxFrags"), cap);
    glUseProgram(program);
    bindLfb();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_COUNT_SUMMARY, summary.id);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    dispatchLinear((uint64_t(w) * uint64_t(h) + 255) / 256);
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    CountSummary c{};
    glGetNamedBufferSubData(summary.id, 0, sizeof c, &c);
    return c;
  }

  // The last capture's stored counts per pixel, row-major (brute force: at most its layers).
  std::vector<uint32_t> readCounts(LfbLayout layout, const LfbOptions& lo, int w, int h) {
    const lfb::TiledViewport tiled(w, h);
    const uint64_t slots = countSlotsOf(layout, w, h);
    std::vector<uint32_t> raw(slots);
    glGetNamedBufferSubData(counts.id, 0, GLsizeiptr(slots * 4), raw.data());
    std::vector<uint32_t> out(size_t(w) * size_t(h));
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const size_t p = size_t(y) * size_t(w) + size_t(x);
        const uint32_t c = layout == LfbLayout::Coalesced
                               ? raw[lfb::tilesIndex(tiled, uint32_t(x), uint32_t(y))]
                               : raw[p];
        out[p] = layout == LfbLayout::BruteForce ? std::min(c, lo.bruteForceLayers) : c;
      }
    return out;
  }

  void bindLfb() {
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LFB_COUNTS, counts.id);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LFB_DATA, data.id);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LFB_OFFSETS, offsets.id);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LFB_NEXT, next.id);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LFB_LOCKS, locks.id);
    glBindBufferBase(GL_ATOMIC_COUNTER_BUFFER, BINDING_LFB_ALLOCATOR, allocator.id);
  }

  static void setLfbUniforms(GLuint program, int w, int h, uint64_t cap) {
    glProgramUniform2ui(program, glGetUniformLocation(program, "uLfbSize"), GLuint(w), GLuint(h));
    if (const GLint loc = glGetUniformLocation(program, "uLfbCapacity"); loc >= 0)
      glProgramUniform1ui(program, loc, GLuint(std::min<uint64_t>(cap, kNull)));
  }

  // Exclusive scan of n uints in buffer `in` into `out` (may be the same), recursively.
  void prefixSum(GLuint in, GLuint out, uint32_t n, size_t level = 0) {
    const uint32_t groups = (n + kScanBlock - 1) / kScanBlock;
    if (level >= scanSums.size()) throw Error("prefix sum over too many elements");
    scanSums[level].ensure(uint64_t(groups) * 4);
    const GLuint scan = computeProgram("prefix_sum.comp", {{"SCAN_MODE", "0"}});
    glUseProgram(scan);
    glProgramUniform1ui(scan, glGetUniformLocation(scan, "uCount"), n);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_SCAN_IN, in);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_SCAN_OUT, out);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_SCAN_SUMS, scanSums[level].id);
    dispatchLinear(groups);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    if (groups == 1) return;
    prefixSum(scanSums[level].id, scanSums[level].id, groups, level + 1);
    const GLuint add = computeProgram("prefix_sum.comp", {{"SCAN_MODE", "1"}});
    glUseProgram(add);
    glProgramUniform1ui(add, glGetUniformLocation(add, "uCount"), n);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_SCAN_OUT, out);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_SCAN_SUMS, scanSums[level].id);
    dispatchLinear(groups);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  }

  void drawScene(const Scene& s, const View& view, GLuint program, int w, int h, CullMode cull) {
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
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_TEXELS, scene.texels);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_TEXTURE_LEVELS, scene.levels);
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
      const GpuMesh& g = scene.meshes[inst.mesh];
      if (g.count == 0) continue;
      const glm::mat4 mvp = viewProj * inst.transform;
      const glm::mat4 mv = viewMatrix * inst.transform;
      glm::mat3 normalMatrix = glm::transpose(glm::inverse(glm::mat3(inst.transform)));
      // Face normals from object-space corners turn with the normal matrix, and flip where the
      // transform mirrors, to stay the world-space cross product the CPU takes.
      if (g.flat && glm::determinant(glm::mat3(inst.transform)) < 0.0f)
        normalMatrix = -normalMatrix;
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
        glUniform1i(locBase, scene.textureLevels[size_t(texture)]);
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

  void drawFullscreen() {
    glBindVertexArray(emptyVao);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }

  GlFrame render(const Scene& s, const View& view, const GlRenderOptions& o);
  void capture(const Scene& s, const View& view, const GlRenderOptions& o, GlFrame& frame);
  void resolve(glm::vec4 background, const GlRenderOptions& o, GlFrame& frame);
};

void GlRenderer::Impl::capture(const Scene& s, const View& view, const GlRenderOptions& o,
                               GlFrame& frame) {
  const int w = o.width, h = o.height;
  const LfbLayout layout = o.layout;
  const LfbOptions& lo = o.lfb;
  const uint64_t pixels = uint64_t(w) * uint64_t(h);
  LfbStats& stats = frame.lfb;
  stats.layout = layout;
  // Until this capture completes, the LFB on the GPU is no frame's.
  capturedWidth = capturedHeight = 0;
  if (layout == LfbLayout::BruteForce && (lo.bruteForceLayers == 0 || lo.bruteForceLayers > 4096))
    throw Error("brute force LFB layers must be between 1 and 4096, not " +
                std::to_string(lo.bruteForceLayers));
  if (layout == LfbLayout::LinkedPages && (lo.pageSize < 1 || lo.pageSize > 64))
    throw Error("linked pages: page size must be between 1 and 64, not " +
                std::to_string(lo.pageSize));
  auto checkBudget = [&](uint64_t bytes, const std::string& what) {
    if (lo.maxMemoryBytes && bytes > lo.maxMemoryBytes)
      throw Error("the LFB needs " + lfb::formatBytes(bytes) + " for " + what +
                  ", over the --max-memory budget of " + lfb::formatBytes(lo.maxMemoryBytes));
  };

  auto t = Clock::now();
  upload(s);
  const double uploadMs = msSince(t);
  ensureFramebuffer(w, h);
  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glViewport(0, 0, w, h);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_BLEND);
  // The capture shaders negate clip y, so window row 0 (memory row 0, gl_FragCoord.y = 0.5) is
  // the CPU's top row and glReadPixels returns rows top first. Negating y rather than choosing
  // GL_UPPER_LEFT keeps llvmpipe's edge tie rule the CPU's top-left rule. It also turns
  // counter-clockwise faces clockwise. The CPU-exact path culls in its geometry shader.
  glFrontFace(GL_CW);
  if (o.cull == CullMode::None || o.exactInterpolation) {
    glDisable(GL_CULL_FACE);
  } else {
    glEnable(GL_CULL_FACE);
    glCullFace(o.cull == CullMode::Back ? GL_BACK : GL_FRONT);
  }
  glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);

  const uint64_t countSlots = countSlotsOf(layout, w, h);
  const uint64_t blocks = countSlots / lfb::kBlockPixels;
  if (capacityLayout != layout) capacity = 0;
  capacityLayout = layout;
  if ((layout == LfbLayout::LinkedLists || layout == LfbLayout::LinkedPages) && capacity == 0) {
    const uint64_t fragments = lo.predictedFragments ? lo.predictedFragments : pixels * 8;
    capacity = layout == LfbLayout::LinkedLists
                   ? std::max<uint64_t>(fragments, 1)
                   : std::max<uint64_t>(fragments / lo.pageSize + pixels / 4, 1);
  }

  double wasted = 0.0;
  uint64_t total = 0;
  for (;;) {
    std::vector<StageTime> stages;
    t = Clock::now();
    counts.ensure((countSlots + 1) * 4);
    locks.ensure(layout == LfbLayout::BruteForce || layout == LfbLayout::LinkedPages ? pixels * 4
                                                                                     : 4);
    allocator.ensure(4);
    switch (layout) {
      case LfbLayout::BruteForce:
        checkBudget(pixels * (4 + uint64_t(lo.bruteForceLayers) * 8) + pixels * 4,
                    std::to_string(lo.bruteForceLayers) + " layers of " + std::to_string(pixels) +
                        " pixels");
        data.ensure(pixels * lo.bruteForceLayers * 8);
        offsets.ensure(4);
        next.ensure(4);
        break;
      case LfbLayout::LinkedLists:
        if (capacity >= kNull)
          throw Error("linked-lists LFB: " + std::to_string(capacity) +
                      " nodes do not fit 32 bits");
        checkBudget(pixels * 8 + capacity * 12, std::to_string(capacity) + " nodes");
        data.ensure(capacity * 8);
        next.ensure(capacity * 4);
        offsets.ensure(pixels * 4);
        break;
      case LfbLayout::LinkedPages:
        if (capacity >= kNull)
          throw Error("linked-pages LFB: " + std::to_string(capacity) +
                      " pages do not fit 32 bits");
        checkBudget(
            pixels * 12 + capacity * (4 + uint64_t(lo.pageSize) * 8),
            std::to_string(capacity) + " pages of " + std::to_string(lo.pageSize) + " fragments");
        data.ensure(capacity * lo.pageSize * 8);
        next.ensure(capacity * 4);
        offsets.ensure(pixels * 4);
        break;
      case LfbLayout::Linearized: offsets.ensure((pixels + 1) * 4); break;
      case LfbLayout::Coalesced:
        offsets.ensure((blocks + 1) * 4);
        blockMax.ensure((blocks + 1) * 4);
        break;
    }
    next.ensure(4);
    data.ensure(8);
    const double allocMs = msSince(t);

    timer.begin(stages, "zero tables");
    counts.fill(0, (countSlots + 1) * 4);
    if (layout == LfbLayout::LinkedLists || layout == LfbLayout::LinkedPages)
      offsets.fill(kNull, pixels * 4);
    if (layout == LfbLayout::BruteForce || layout == LfbLayout::LinkedPages)
      locks.fill(0, pixels * 4);
    allocator.fill(0, 4);
    glMemoryBarrier(GL_ALL_BARRIER_BITS);
    timer.end();
    stages.push_back({"geometry upload", uploadMs});
    if (allocMs > 0.05) stages.push_back({"allocate tables", allocMs});
    bindLfb();

    if (twoPass(layout)) {
      const GLuint countProgram = captureProgram(layout, lo, o.shading, 0, o.exactInterpolation);
      setLfbUniforms(countProgram, w, h, capacity);
      timer.begin(stages, "count render");
      drawScene(s, view, countProgram, w, h, o.cull);
      glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
      timer.end();

      if (layout == LfbLayout::Linearized) {
        timer.begin(stages, "prefix sums");
        prefixSum(counts.id, offsets.id, uint32_t(pixels + 1));
      } else {
        timer.begin(stages, "block max + prefix scan");
        const GLuint bm = computeProgram("block_max.comp");
        glUseProgram(bm);
        glProgramUniform1ui(bm, glGetUniformLocation(bm, "uBlocks"), GLuint(blocks));
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_LFB_COUNTS, counts.id);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_BLOCK_MAX, blockMax.id);
        blockMax.fill(0, (blocks + 1) * 4);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        dispatchLinear((blocks + 255) / 256);
        glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
        prefixSum(blockMax.id, offsets.id, uint32_t(blocks + 1));
      }
      timer.end();
      // The allocation needs the total on the CPU: the scan's last element.
      t = afterGpu();
      uint32_t last = 0;
      const uint64_t lastIndex = layout == LfbLayout::Linearized ? pixels : blocks;
      glGetNamedBufferSubData(offsets.id, GLintptr(lastIndex * 4), 4, &last);
      const uint64_t slots =
          layout == LfbLayout::Linearized ? uint64_t(last) : uint64_t(last) * lfb::kBlockPixels;
      checkBudget(slots * 8 + (countSlots + blocks) * 4, std::to_string(slots) + " fragment slots");
      data.ensure(slots * 8);
      stats.allocatedFragments = slots;
      stages.push_back({"allocate", msSince(t)});
      bindLfb();

      const GLuint fillProgram = captureProgram(layout, lo, o.shading, 1, o.exactInterpolation);
      setLfbUniforms(fillProgram, w, h, capacity);
      timer.begin(stages, "main render");
      counts.fill(0, countSlots * 4);
      glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
      drawScene(s, view, fillProgram, w, h, o.cull);
      glMemoryBarrier(GL_ALL_BARRIER_BITS);
      timer.end();
      timer.resolve();
      stats.stages = std::move(stages);
      break;
    }

    const GLuint program = captureProgram(layout, lo, o.shading, 1, o.exactInterpolation);
    setLfbUniforms(program, w, h, capacity);
    timer.begin(stages, "main render");
    drawScene(s, view, program, w, h, o.cull);
    glMemoryBarrier(GL_ALL_BARRIER_BITS);
    timer.end();
    if (layout == LfbLayout::BruteForce) {
      stats.allocatedFragments = pixels * lo.bruteForceLayers;
      timer.resolve();
      stats.stages = std::move(stages);
      break;
    }
    uint32_t needed = 0;
    glGetNamedBufferSubData(allocator.id, 0, 4, &needed);
    total = needed;
    if (needed <= capacity) {
      stats.allocatedFragments =
          layout == LfbLayout::LinkedLists ? capacity : capacity * lo.pageSize;
      timer.resolve();
      stats.stages = std::move(stages);
      break;
    }
    // Short: every node or page start was counted; grow to that and render again.
    ++stats.rerenders;
    capacity = needed;
    timer.resolve();
    for (const StageTime& st : stages) wasted += st.ms;
  }
  if (stats.rerenders)
    stats.stages.insert(stats.stages.begin(), {"short-allocation renders", wasted});

  // The counts summarised on the GPU (a few words read back, not a count per pixel): the
  // stats here, and the peak and BMA's intervals for the resolve.
  t = afterGpu();
  captured = summarize(layout, lo, w, h, UINT32_MAX);
  capturedWidth = w;
  capturedHeight = h;
  capturedLayout = layout;
  const uint64_t stored = gl::wide(captured.stored);
  const uint64_t dropped = gl::wide(captured.counted) - stored;
  stats.fragments = stored;
  stats.droppedFragments = dropped;
  stats.droppedPixels = captured.overLayers;
  stats.stages.push_back({"count summary", msSince(t)});
  frame.counts.clear();
  if (o.readCounts) {
    t = Clock::now();
    frame.counts = readCounts(layout, lo, w, h);
    stats.stages.push_back({"read counts", msSince(t)});
  }
  stats.raster.trianglesSubmitted = s.triangleCount();
  stats.raster.fragmentsPerPass.assign(twoPass(layout) ? 2 : 1, stored + dropped);

  // Memory by part, as the CPU layouts report it, with the tables only the GPU keeps.
  stats.memory = lfb::layoutMemory({.layout = layout,
                                    .pixels = pixels,
                                    .stored = stored,
                                    .fragmentBytes = sizeof(Fragment),
                                    .layers = lo.bruteForceLayers,
                                    .pageSize = lo.pageSize,
                                    .capacity = capacity,
                                    .pagesUsed = std::min<uint64_t>(total, capacity),
                                    .countSlots = countSlots,
                                    .slots = stats.allocatedFragments},
                                   lfb::MemorySide::Gpu);
}

void GlRenderer::Impl::resolve(glm::vec4 bg, const GlRenderOptions& o, GlFrame& frame) {
  const int w = o.width, h = o.height;
  const ResolveOptions& r = o.resolve;
  if (!fbo || fboWidth != w || fboHeight != h || capturedWidth != w || capturedHeight != h ||
      capturedLayout != o.layout)
    throw Error("GL resolve: the last capture was not of this size and layout");
  checkGlSupport(o.layout, r);
  frame.resolve = ResolveStats{};
  ResolveStats& stats = frame.resolve;
  auto t = Clock::now();
  const uint32_t cap = r.maxFrags ? r.maxFrags : UINT32_MAX;
  // The capture's summary holds the uncapped intervals; a cap moves pixels between them.
  CountSummary cs = captured;
  if (r.maxFrags) {
    t = afterGpu();
    cs = summarize(o.layout, o.lfb, w, h, cap);
    stats.stages.push_back({"count summary", msSince(t)});
  }
  const uint32_t peak = cs.peak;
  stats.peak = peak;
  stats.maxFrags = r.maxFrags ? r.maxFrags : std::max(1u, std::bit_ceil(peak));
  stats.sortedPixels = cs.pixels;
  stats.droppedPixels = cs.overCap;
  stats.droppedFragments = gl::wide(cs.droppedByCap);
  std::vector<uint64_t> intervals;
  for (size_t i = 0; i < std::size(cs.intervals); ++i)
    if (cs.intervals[i]) {
      intervals.resize(i + 1, 0);
      intervals[i] = cs.intervals[i];
    }

  glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  glViewport(0, 0, w, h);
  glDisable(GL_CULL_FACE);
  bindLfb();
  const GLuint tilesX = GLuint((w + 15) / 16), tilesY = GLuint((h + 15) / 16);
  if (r.technique.presort) {
    // Templates from each tile's centre pixel (Presort.cpp), on the GPU: the template sizes,
    // scanned into offsets; only their total comes back, to size the templates' buffers.
    t = afterGpu();
    const uint32_t limit = std::min<uint32_t>(std::min(peak, cap), 65535);
    const uint64_t tiles = uint64_t(tilesX) * tilesY;
    presortOffsets.ensure((tiles + 1) * 4);
    presortOffsets.fill(0, (tiles + 1) * 4);
    const GLuint sizes =
        programs.get({"", "", "presort_offsets.comp", lfbDefines(o.layout, o.lfb)});
    setLfbUniforms(sizes, w, h, capacity);
    glProgramUniform2ui(sizes, glGetUniformLocation(sizes, "uTiles"), tilesX, tilesY);
    glProgramUniform1ui(sizes, glGetUniformLocation(sizes, "uLimit"), limit);
    glUseProgram(sizes);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_PRESORT_OFFSETS, presortOffsets.id);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    glDispatchCompute(GLuint((tiles + 63) / 64), 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    prefixSum(presortOffsets.id, presortOffsets.id, uint32_t(tiles + 1));
    bindLfb();  // the scan used the LFB's bindings
    glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
    uint32_t templateEntries = 0;
    glGetNamedBufferSubData(presortOffsets.id, GLintptr(tiles * 4), 4, &templateEntries);
    presortKeys.ensure(uint64_t(templateEntries) * 8);
    presortPerm.ensure(uint64_t(templateEntries) * 4);
    presortStats.ensure(4);
    presortStats.fill(0, 4);
    stats.stages.push_back({"presort offsets", msSince(t)});
    const GLuint program =
        programs.get({"", "", "presort_templates.comp", lfbDefines(o.layout, o.lfb)});
    setLfbUniforms(program, w, h, capacity);
    glProgramUniform2ui(program, glGetUniformLocation(program, "uTiles"), tilesX, tilesY);
    glUseProgram(program);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_PRESORT_OFFSETS, presortOffsets.id);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_PRESORT_KEYS, presortKeys.id);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_PRESORT_PERM, presortPerm.id);
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_PRESORT_STATS, presortStats.id);
    timer.begin(stats.stages, "presort templates");
    glDispatchCompute((tilesX * tilesY + 63) / 64, 1, 1);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
    timer.end();
  }
  auto setResolveUniforms = [&](GLuint program) {
    setLfbUniforms(program, w, h, capacity);
    glProgramUniform4f(program, glGetUniformLocation(program, "uBackground"), bg.r, bg.g, bg.b,
                       bg.a);
    if (const GLint loc = glGetUniformLocation(program, "uEarlyExit"); loc >= 0)
      glProgramUniform1f(program, loc, r.earlyExitVisibility);
    if (const GLint loc = glGetUniformLocation(program, "uTiles"); loc >= 0)
      glProgramUniform2ui(program, loc, tilesX, tilesY);
  };

  const bool bma = r.technique.allocation == Allocation::Bma &&
                   r.technique.sort != SortKind::RegisterBlockGlobal;
  if (bma) stats.intervalPixels = intervals;
  if (o.resolveStage == GlResolveStage::Compute) {
    glBindImageTexture(BINDING_RESOLVE_IMAGE, colour, 0, GL_FALSE, 0, GL_WRITE_ONLY, GL_RGBA32F);
    // BMA's lists leave out pixels without fragments; BASE writes every pixel, and the clear
    // (a few microseconds on a GPU) means a dispatch that missed some cannot pass for right
    // by leaving the last frame's image behind.
    auto clearTarget = [&] {
      glClearTexImage(colour, 0, GL_RGBA, GL_FLOAT, &bg[0]);
      glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    };
    if (!bma) {
      const GLuint program =
          resolveProgram(o.layout, o.lfb, r, stats.maxFrags, GlResolveStage::Compute, false);
      setResolveUniforms(program);
      glUseProgram(program);
      timer.begin(stats.stages, "sort + composite");
      clearTarget();
      glDispatchCompute(GLuint((w + 7) / 8), GLuint((h + 7) / 8), 1);
      timer.end();
    } else {
      // BMA without a stencil buffer: each covered pixel appended to its interval's list, from
      // cursors at the intervals' exclusive sums, then one dispatch per interval over its list.
      std::vector<uint32_t> begins(intervals.size() + 1, 0);
      for (size_t i = 0; i < intervals.size(); ++i)
        begins[i + 1] = begins[i] + uint32_t(intervals[i]);
      intervalCursors.ensure(begins.size() * 4);
      glNamedBufferSubData(intervalCursors.id, 0, GLsizeiptr(begins.size() * 4), begins.data());
      intervalPixels.ensure(uint64_t(begins.back()) * 4);
      const GLuint bin = computeProgram("bma_bin.comp", lfbDefines(o.layout, o.lfb));
      setLfbUniforms(bin, w, h, capacity);
      glProgramUniform1ui(bin, glGetUniformLocation(bin, "uMaxFrags"), cap);
      glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_INTERVAL_PIXELS, intervalPixels.id);
      glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_INTERVAL_CURSORS, intervalCursors.id);
      glUseProgram(bin);
      timer.begin(stats.stages, "interval lists");
      dispatchLinear((uint64_t(w) * uint64_t(h) + 255) / 256);
      glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
      timer.end();
      timer.begin(stats.stages, "sort + composite");
      clearTarget();
      for (uint32_t i = 0; i < intervals.size(); ++i) {
        if (!intervals[i]) continue;
        const GLuint program = resolveProgram(o.layout, o.lfb, r, std::min(bmaIntervalMax(i), cap),
                                              GlResolveStage::Compute, true);
        setResolveUniforms(program);
        glProgramUniform1ui(program, glGetUniformLocation(program, "uListBegin"), begins[i]);
        glProgramUniform1ui(program, glGetUniformLocation(program, "uListCount"),
                            uint32_t(intervals[i]));
        glUseProgram(program);
        dispatchLinear((intervals[i] + 63) / 64);
      }
      timer.end();
    }
    glMemoryBarrier(GL_FRAMEBUFFER_BARRIER_BIT | GL_TEXTURE_UPDATE_BARRIER_BIT);
  } else if (!bma) {
    const GLuint program =
        resolveProgram(o.layout, o.lfb, r, stats.maxFrags, GlResolveStage::Fragment, false);
    setResolveUniforms(program);
    glUseProgram(program);
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glDisable(GL_STENCIL_TEST);
    timer.begin(stats.stages, "sort + composite");
    drawFullscreen();
    timer.end();
  } else {
    // BMA (section 4.3): a mask pass per interval writes the interval into the stencil buffer,
    // then one program per interval, specialised for its maximum, runs where stencil EQUALs it.
    const GLuint mask = maskProgram(o.layout, o.lfb);
    setLfbUniforms(mask, w, h, capacity);
    glProgramUniform1ui(mask, glGetUniformLocation(mask, "uMaxFrags"), cap);
    const GLint locInterval = glGetUniformLocation(mask, "uInterval");
    timer.begin(stats.stages, "stencil masks");
    glColorMask(GL_FALSE, GL_FALSE, GL_FALSE, GL_FALSE);
    glStencilMask(0xff);
    glClearStencil(0);
    glClear(GL_STENCIL_BUFFER_BIT);
    glEnable(GL_STENCIL_TEST);
    glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
    glUseProgram(mask);
    for (uint32_t i = 0; i < intervals.size(); ++i) {
      if (!intervals[i]) continue;
      if (i >= 255) throw Error("depth complexity beyond the stencil buffer's 255 intervals");
      glProgramUniform1ui(mask, locInterval, i);
      glStencilFunc(GL_ALWAYS, GLint(i + 1), 0xff);
      drawFullscreen();
    }
    timer.end();
    timer.begin(stats.stages, "sort + composite");
    glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
    glClearColor(bg.r, bg.g, bg.b, bg.a);
    glClear(GL_COLOR_BUFFER_BIT);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    for (uint32_t i = 0; i < intervals.size(); ++i) {
      if (!intervals[i]) continue;
      const GLuint program = resolveProgram(o.layout, o.lfb, r, std::min(bmaIntervalMax(i), cap),
                                            GlResolveStage::Fragment, false);
      setResolveUniforms(program);
      glUseProgram(program);
      glStencilFunc(GL_EQUAL, GLint(i + 1), 0xff);
      drawFullscreen();
    }
    timer.end();
    glDisable(GL_STENCIL_TEST);
  }
  glMemoryBarrier(GL_ALL_BARRIER_BITS);
  timer.resolve();
  if (r.technique.presort) {
    uint32_t presorted = 0;
    glGetNamedBufferSubData(presortStats.id, 0, 4, &presorted);
    stats.presortedPixels = presorted;
  }

  t = Clock::now();
  frame.image = Image(w, h);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, frame.image.pixels.data());
  if (const GLenum e = glGetError(); e != GL_NO_ERROR)
    throw Error("OpenGL error " + hex(e) + " during the frame");
  stats.stages.push_back({"read image", msSince(t)});
}

GlFrame GlRenderer::Impl::render(const Scene& s, const View& view, const GlRenderOptions& o) {
  if (o.width <= 0 || o.height <= 0 || o.width > 16384 || o.height > 16384)
    throw Error("image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                " is out of range (1 to 16384 per side)");
  checkGlSupport(o.layout, o.resolve);
  context.makeCurrent();
  GlFrame frame;
  capture(s, view, o, frame);
  resolve(s.background, o, frame);
  return frame;
}

GlRenderer::GlRenderer() : mImpl(std::make_unique<Impl>()) {}
GlRenderer::~GlRenderer() = default;

GlFrame GlRenderer::capture(const Scene& scene, const View& view, const GlRenderOptions& o) {
  if (o.width <= 0 || o.height <= 0 || o.width > 16384 || o.height > 16384)
    throw Error("image size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                " is out of range (1 to 16384 per side)");
  mImpl->context.makeCurrent();
  GlFrame frame;
  mImpl->capture(scene, view, o, frame);
  return frame;
}

void GlRenderer::resolve(glm::vec4 background, const GlRenderOptions& o, GlFrame& frame) {
  mImpl->context.makeCurrent();
  mImpl->resolve(background, o, frame);
}

DeepImage GlRenderer::readDeepImage(const GlRenderOptions& o, const GlFrame& frame) {
  Impl& m = *mImpl;
  m.context.makeCurrent();
  const size_t pixels = size_t(o.width) * size_t(o.height);
  if (m.capturedWidth != o.width || m.capturedHeight != o.height || m.capturedLayout != o.layout)
    throw Error("GL read-back: the last capture was not of this size and layout");
  std::vector<uint32_t> readBack;
  if (frame.counts.size() != pixels) readBack = m.readCounts(o.layout, o.lfb, o.width, o.height);
  const std::vector<uint32_t>& counts = readBack.empty() ? frame.counts : readBack;
  std::vector<uint64_t> offsets(pixels + 1, 0);
  std::vector<uint32_t> offsets32(pixels);
  for (size_t p = 0; p < pixels; ++p) {
    offsets32[p] = uint32_t(offsets[p]);
    offsets[p + 1] = offsets[p] + counts[p];
  }
  if (offsets.back() >= kNull) throw Error("GL read-back: too many fragments for 32-bit offsets");
  Buffer in, out;
  in.ensure(pixels * 4);
  glNamedBufferSubData(in.id, 0, GLsizeiptr(pixels * 4), offsets32.data());
  out.ensure(offsets.back() * 8);
  const GLuint program =
      m.programs.get({"", "", "lfb_export.comp", Impl::lfbDefines(o.layout, o.lfb)});
  Impl::setLfbUniforms(program, o.width, o.height, m.capacity);
  glUseProgram(program);
  m.bindLfb();
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_EXPORT_OFFSETS, in.id);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_EXPORT_DATA, out.id);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  dispatchLinear((pixels + 255) / 256);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT | GL_SHADER_STORAGE_BARRIER_BIT);
  std::vector<Fragment> fragments(offsets.back());
  if (!fragments.empty())
    glGetNamedBufferSubData(out.id, 0, GLsizeiptr(fragments.size() * 8), fragments.data());
  return DeepImage(o.width, o.height, std::move(offsets), std::move(fragments));
}

const std::string& GlRenderer::description() const {
  return mImpl->context.description();
}

GlFrame GlRenderer::render(const Scene& scene, const View& view, const GlRenderOptions& options) {
  return mImpl->render(scene, view, options);
}

size_t GlRenderer::compilePermutations(LfbLayout layout, const LfbOptions& lfb,
                                       const ResolveOptions& resolve, Shading shading,
                                       uint32_t maxFrags) {
  checkGlSupport(layout, resolve);
  mImpl->context.makeCurrent();
  for (int pass = twoPass(layout) ? 0 : 1; pass <= 1; ++pass)
    for (bool exact : {true, false}) mImpl->captureProgram(layout, lfb, shading, pass, exact);
  mImpl->computeProgram("prefix_sum.comp", {{"SCAN_MODE", "0"}});
  mImpl->computeProgram("prefix_sum.comp", {{"SCAN_MODE", "1"}});
  if (layout == LfbLayout::Coalesced) mImpl->computeProgram("block_max.comp");
  mImpl->programs.get({"", "", "lfb_export.comp", Impl::lfbDefines(layout, lfb)});
  mImpl->computeProgram("count_summary.comp", Impl::lfbDefines(layout, lfb));
  if (resolve.technique.presort) {
    mImpl->programs.get({"", "", "presort_offsets.comp", Impl::lfbDefines(layout, lfb)});
    mImpl->programs.get({"", "", "presort_templates.comp", Impl::lfbDefines(layout, lfb)});
  }
  const bool bma = resolve.technique.allocation == Allocation::Bma &&
                   resolve.technique.sort != SortKind::RegisterBlockGlobal;
  if (bma) {
    mImpl->maskProgram(layout, lfb);
    mImpl->computeProgram("bma_bin.comp", Impl::lfbDefines(layout, lfb));
  }
  // BASE sizes MAX_FRAGS to powers of two; BMA intervals have maxima 8, 16, 32, ...
  for (uint32_t m = bma ? 8 : 1; m <= maxFrags; m *= 2)
    for (GlResolveStage stage : {GlResolveStage::Fragment, GlResolveStage::Compute})
      mImpl->resolveProgram(layout, lfb, resolve, m, stage,
                            bma && stage == GlResolveStage::Compute);
  return mImpl->programs.size();
}

}  // namespace deepimage
