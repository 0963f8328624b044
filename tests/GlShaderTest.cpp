// The GL shaders: the preprocessor (includes, defines, line map), every program permutation the
// CLI can select compiling on the driver, a driver error in an included file reported with
// that file's name and line, and shading arithmetic that rounds as the CPU's.
#include <epoxy/gl.h>
#include <gtest/gtest.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <glm/glm.hpp>
#include <random>
#include <vector>

#include "GlTestSupport.h"
#include "deepimage/Error.h"
#include "deepimage/Technique.h"
#include "gl/ProgramCache.h"
#include "gl/RegisterSortGenerator.h"
#include "gl/ShaderLibrary.h"

namespace deepimage {
namespace {

using gl::ShaderLibrary;

TEST(GlShaderPreprocessor, IncludesOnceWithLineDirectivesAndDefines) {
  ShaderLibrary lib({{"a.glsl", "#include \"b.glsl\"\nvoid a() {}\n#include \"b.glsl\"\n"},
                     {"b.glsl", "// b\nvoid b() {}\n"}});
  const gl::AssembledShader s = lib.assemble("a.glsl", {{"MAX_FRAGS", "16"}});
  EXPECT_EQ(s.text.rfind("#version 450 core\n", 0), 0u);
  EXPECT_NE(s.text.find("#define MAX_FRAGS 16\n"), std::string::npos);
  ASSERT_EQ(s.files.size(), 3u);
  EXPECT_EQ(s.files[1], "a.glsl");
  EXPECT_EQ(s.files[2], "b.glsl");
  // Each file's lines are numbered from 100000 x its source-string number too (Mesa reports
  // every message as source 0).
  EXPECT_NE(s.text.find("#line 200001 2\n// b\nvoid b() {}\n#line 100002 1\nvoid a() {}\n"),
            std::string::npos);
  // The second include of b.glsl adds nothing.
  EXPECT_EQ(s.text.find("void b()"), s.text.rfind("void b()"));
}

TEST(GlShaderPreprocessor, DropsTheCppSectionsOfSharedHeaders) {
  ShaderLibrary lib({{"a.glsl", "#include \"shared.h\"\nvoid a() {}\n"},
                     {"shared.h",
                      "#ifdef __cplusplus\n#include <cstdint>\n#if 1\nusing uint = int;\n#endif\n"
                      "#else\nuint glslOnly;\n#endif\n#define SHARED 1\n"
                      "#ifdef __cplusplus\nstatic_assert(SHARED == 1);\n#endif\nuint after;\n"}});
  const gl::AssembledShader s = lib.assemble("a.glsl", {});
  for (const char* cpp : {"cstdint", "using uint", "static_assert", "__cplusplus", "#else"})
    EXPECT_EQ(s.text.find(cpp), std::string::npos) << cpp;
  // Dropped lines stay as blank lines, so the lines after them keep their numbers.
  EXPECT_NE(s.text.find("#line 200001 2\n\n\n\n\n\n\nuint glslOnly;\n\n#define SHARED 1\n"
                        "\n\n\nuint after;\n"),
            std::string::npos)
      << s.text;
  // GlShared.h itself: every binding, layout and struct reaches GLSL, no C++ does.
  const gl::AssembledShader shared = ShaderLibrary().assemble("GlShared.h", {});
  EXPECT_NE(shared.text.find("#define BINDING_COUNT_SUMMARY"), std::string::npos);
  EXPECT_NE(shared.text.find("struct CountSummary {"), std::string::npos);
  EXPECT_EQ(shared.text.find("static_assert("), std::string::npos);
  EXPECT_EQ(shared.text.find("namespace deepimage"), std::string::npos);
}

TEST(GlShaderPreprocessor, MissingFilesAndCyclesAreErrors) {
  ShaderLibrary lib({{"a.glsl", "#include \"b.glsl\"\n"}, {"b.glsl", "#include \"a.glsl\"\n"}});
  EXPECT_THROW(lib.assemble("a.glsl", {}), Error);
  EXPECT_THROW(lib.assemble("none.glsl", {}), Error);
}

TEST(GlShaderPreprocessor, MapsMesaAndNvidiaLocations) {
  const std::vector<std::string> files = {"<defines>", "main.comp", "inc.glsl"};
  EXPECT_EQ(gl::mapShaderLog("2:7(12): error: `x' undeclared\n", files),
            "inc.glsl:7:12: error: `x' undeclared\n");
  EXPECT_EQ(gl::mapShaderLog("0:200007(12): error: `x' undeclared\n", files),
            "inc.glsl:7:12: error: `x' undeclared\n");
  EXPECT_EQ(gl::mapShaderLog("1(3) : error C1008: undefined variable \"x\"\n", files),
            "main.comp:3: error C1008: undefined variable \"x\"\n");
}

TEST(GlShaderPreprocessor, RegisterSortIsUnrolledForEveryBlockSize) {
  const std::string code = gl::generateRegisterSort();
  for (int k : {1, 2, 4, 8, 16, 32})
    EXPECT_NE(code.find("#if RS_BLOCK == " + std::to_string(k)) == std::string::npos &&
                  code.find("#elif RS_BLOCK == " + std::to_string(k)) == std::string::npos,
              true)
        << k;
  EXPECT_NE(code.find("rsCas(r30, r31);"), std::string::npos);
}

TEST(GlShaders, DriverErrorInAnIncludedFileNamesThatFileAndLine) {
  test::sharedGlRenderer();  // a current context
  ShaderLibrary lib({{"main.comp",
                      "layout(local_size_x = 1) in;\n#include \"helper.glsl\"\n"
                      "void main() { helper(); }\n"},
                     {"helper.glsl", "// a helper\n\nvoid helper() { undeclaredThing = 1; }\n"}});
  gl::ProgramCache cache(lib);
  try {
    cache.get({"", "", "main.comp", {}});
    FAIL() << "the broken shader compiled";
  } catch (const Error& e) {
    const std::string message = e.what();
    std::printf("%s\n", message.c_str());
    EXPECT_NE(message.find("helper.glsl:3:"), std::string::npos) << message;
  }
}

TEST(GlShaders, EveryPermutationTheCliCanSelectCompiles) {
  GlRenderer& gl = test::sharedGlRenderer();
  const auto start = std::chrono::steady_clock::now();
  size_t programs = 0;
  for (LfbLayout layout : kAllLfbLayouts) {
    for (const Technique& t : allTechniques(true)) {
      for (CompositeOperator op : {CompositeOperator::Over, CompositeOperator::Under}) {
        ResolveOptions ro;
        ro.technique = t;
        ro.op = op;
        try {
          checkGlSupport(layout, ro);
        } catch (const Error&) {
          continue;  // refused by the CLI with a message, so never compiled
        }
        SCOPED_TRACE(std::string(toString(layout)) + " " + t.name());
        // MAX_FRAGS up to 128 covers BASE's powers of two and BMA's first five intervals;
        // larger sizes differ only in array lengths.
        // PRESORT variants differ from the plain ones only in the template code: sizes to 8.
        for (Shading shading : {Shading::Lit, Shading::Unlit, Shading::Uv, Shading::Normal})
          programs = gl.compilePermutations(layout, LfbOptions{}, ro, shading,
                                            shading != Shading::Lit ? 1
                                            : t.presort             ? 8
                                                                    : 128);
      }
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("  %zu programs compiled and linked in %.1f s\n", programs, s);
  EXPECT_GT(programs, 100u);
}

// Runs `body` (GLSL that sets vec4 r from vec4 a and b, after shading.glsl) on pairs of inputs
// in a compute shader and returns each pair's r.
std::vector<glm::vec4> runShadingProbe(const std::string& body, const std::vector<glm::vec4>& in) {
  test::sharedGlRenderer();  // a current context
  ShaderLibrary lib;
  lib.set("probe.comp",
          "layout(local_size_x = 64) in;\n#include \"shading.glsl\"\n"
          "layout(std430, binding = 0) readonly buffer In { vec4 inputs[]; };\n"
          "layout(std430, binding = 1) writeonly buffer Out { vec4 outputs[]; };\n"
          "void main() {\n  uint i = gl_GlobalInvocationID.x;\n"
          "  vec4 a = inputs[2u * i], b = inputs[2u * i + 1u], r;\n" +
              body + "\n  outputs[i] = r;\n}\n");
  gl::ProgramCache cache(lib);
  const GLuint program = cache.get({"", "", "probe.comp", {{"SHADING", "SHADING_LIT"}}});
  const size_t n = in.size() / 2;
  EXPECT_EQ(n % 64, 0u);
  GLuint buffers[2];
  glCreateBuffers(2, buffers);
  glNamedBufferStorage(buffers[0], GLsizeiptr(in.size() * sizeof(glm::vec4)), in.data(), 0);
  glNamedBufferStorage(buffers[1], GLsizeiptr(n * sizeof(glm::vec4)), nullptr, 0);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 0, buffers[0]);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, 1, buffers[1]);
  glUseProgram(program);
  glDispatchCompute(GLuint(n / 64), 1, 1);
  glMemoryBarrier(GL_BUFFER_UPDATE_BARRIER_BIT);
  std::vector<glm::vec4> out(n);
  glGetNamedBufferSubData(buffers[1], 0, GLsizeiptr(n * sizeof(glm::vec4)), out.data());
  glDeleteBuffers(2, buffers);
  glUseProgram(0);
  return out;
}

// Pairs of vectors with components in [-1, 1]: normals before normalizing, lights.
std::vector<glm::vec4> randomPairs(size_t pairs) {
  std::mt19937 rng(2026);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<glm::vec4> v(2 * pairs);
  for (glm::vec4& x : v) x = glm::vec4(u(rng), u(rng), u(rng), u(rng));
  return v;
}

size_t differingBits(float a, float b) {
  return std::bit_cast<uint32_t>(a) != std::bit_cast<uint32_t>(b) ? 1 : 0;
}

// GLSL's dot() sums its products in an order of the driver's (llvmpipe's starts with z), which
// rounds differently from glm::dot's x, y, z in about a third of cases: shading.glsl's dotCpu
// takes glm's order. (The lit term's dot() moved one atrium v1 fragment's blue a code at 160x90.)
TEST(GlShaders, DotSumsInTheCpusOrder) {
  const std::vector<glm::vec4> in = randomPairs(1 << 14);
  const std::vector<glm::vec4> out =
      runShadingProbe("r = vec4(dotCpu(a.xyz, b.xyz), dotCpu(a.xy, b.zw), 0.0, 0.0);", in);
  size_t differing = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    const glm::vec4 a = in[2 * i], b = in[2 * i + 1];
    differing += differingBits(out[i].x, glm::dot(glm::vec3(a), glm::vec3(b)));
    differing += differingBits(out[i].y, glm::dot(glm::vec2(a), glm::vec2(b.z, b.w)));
  }
  EXPECT_EQ(differing, 0u) << "of " << 2 * out.size() << " dot products";
}

// safeNormalize gives FragmentShader's normal, n * (1 / sqrt(glm::dot(n, n))), to the bit (with
// GLSL's dot() for the squared length, about one normal in ten differed on llvmpipe).
TEST(GlShaders, NormaliseRoundsAsTheCpu) {
  const std::vector<glm::vec4> in = randomPairs(1 << 14);
  const std::vector<glm::vec4> out = runShadingProbe("r = vec4(safeNormalize(a.xyz), 0.0);", in);
  size_t differing = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    const glm::vec3 n(in[2 * i]);
    const float len2 = glm::dot(n, n);
    const glm::vec3 expected = len2 > 0.0f ? n * (1.0f / std::sqrt(len2)) : glm::vec3(0, 0, 1);
    size_t d = 0;
    for (int c = 0; c < 3; ++c) d += differingBits(out[i][c], expected[c]);
    differing += d ? 1 : 0;
  }
  EXPECT_EQ(differing, 0u) << "of " << out.size() << " normals";
}

}  // namespace
}  // namespace deepimage
