// The GL shaders: the preprocessor (includes, defines, line map), every program permutation the
// CLI can select compiling on the driver, and a driver error in an included file reported with
// that file's name and line.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>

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

}  // namespace
}  // namespace deepimage
