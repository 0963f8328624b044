#pragma once
// GLSL sources by file name, and the small preprocessor that assembles them: `#include "..."`
// (each file once, like #pragma once), injected #defines, and a `#line` directive with its own
// source-string number per file so that driver messages can be mapped back to file:line.
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace deepimage::gl {

struct ShaderFile {
  std::string name;  // "lfb.glsl"
  std::string text;
};

// The files under src/gl/shaders, embedded at build time (generated source).
const std::vector<ShaderFile>& embeddedShaderFiles();

using ShaderDefines = std::vector<std::pair<std::string, std::string>>;

struct AssembledShader {
  std::string text;                // starts with #version
  std::vector<std::string> files;  // source-string number -> file name; 0 is the defines
};

class ShaderLibrary {
 public:
  // The embedded files.
  ShaderLibrary();
  explicit ShaderLibrary(const std::vector<ShaderFile>& files);

  // Adds or replaces a file (generated code, or a test's deliberate error).
  void set(const std::string& name, std::string text);
  bool has(const std::string& name) const { return mFiles.count(name) != 0; }

  // Throws Error for a missing file, an include cycle or a malformed directive.
  AssembledShader assemble(const std::string& name, const ShaderDefines& defines) const;

 private:
  void append(const std::string& name, AssembledShader& out, std::vector<std::string>& stack,
              std::vector<std::string>& included) const;

  std::map<std::string, std::string> mFiles;
};

// Rewrites a compiler log's "N:L(C):" (Mesa) and "N(L) :" (NVIDIA) locations, where N is a
// source-string number, as "file:L:".
std::string mapShaderLog(const std::string& log, const std::vector<std::string>& files);

}  // namespace deepimage::gl
