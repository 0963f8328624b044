#include "gl/ProgramCache.h"

#include <epoxy/gl.h>

#include <algorithm>

#include "deepimage/Error.h"

namespace deepimage::gl {
namespace {

std::string key(const ProgramDesc& d) {
  ShaderDefines defines = d.defines;
  std::sort(defines.begin(), defines.end());
  std::string k = d.vertex + "|" + d.geometry + "|" + d.fragment + "|" + d.compute;
  for (const auto& [name, value] : defines) k += "|" + name + "=" + value;
  return k;
}

}  // namespace

ProgramCache::~ProgramCache() {
  for (const auto& [k, program] : mPrograms) glDeleteProgram(program);
}

uint32_t ProgramCache::compileStage(uint32_t type, const std::string& file,
                                    const ShaderDefines& defines) {
  const AssembledShader source = mLibrary.assemble(file, defines);
  const GLuint shader = glCreateShader(type);
  const char* text = source.text.c_str();
  glShaderSource(shader, 1, &text, nullptr);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &length);
    std::string log(size_t(std::max(length, 1)), '\0');
    glGetShaderInfoLog(shader, length, nullptr, log.data());
    glDeleteShader(shader);
    std::string defs;
    for (const auto& [name, value] : defines) defs += " " + name + "=" + value;
    throw Error("GLSL compile error in " + file + " (defines:" + defs + "):\n" +
                mapShaderLog(log.c_str(), source.files));
  }
  return shader;
}

uint32_t ProgramCache::get(const ProgramDesc& desc) {
  const std::string k = key(desc);
  if (const auto it = mPrograms.find(k); it != mPrograms.end()) return it->second;
  std::vector<GLuint> shaders;
  try {
    if (!desc.compute.empty()) {
      shaders.push_back(compileStage(GL_COMPUTE_SHADER, desc.compute, desc.defines));
    } else {
      shaders.push_back(compileStage(GL_VERTEX_SHADER, desc.vertex, desc.defines));
      if (!desc.geometry.empty())
        shaders.push_back(compileStage(GL_GEOMETRY_SHADER, desc.geometry, desc.defines));
      shaders.push_back(compileStage(GL_FRAGMENT_SHADER, desc.fragment, desc.defines));
    }
  } catch (...) {
    for (GLuint s : shaders) glDeleteShader(s);
    throw;
  }
  const GLuint program = glCreateProgram();
  for (GLuint s : shaders) glAttachShader(program, s);
  glLinkProgram(program);
  for (GLuint s : shaders) glDeleteShader(s);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint length = 0;
    glGetProgramiv(program, GL_LINK_STATUS, &length);
    glGetProgramiv(program, GL_INFO_LOG_LENGTH, &length);
    std::string log(size_t(std::max(length, 1)), '\0');
    glGetProgramInfoLog(program, length, nullptr, log.data());
    glDeleteProgram(program);
    throw Error("GLSL link error (" + k + "):\n" + std::string(log.c_str()));
  }
  mPrograms.emplace(k, program);
  return program;
}

}  // namespace deepimage::gl
