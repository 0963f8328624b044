#pragma once
// Shader programs compiled on demand and kept by permutation: the stage files plus the set of
// injected defines. A compile or link failure throws Error with the log mapped to file:line.
#include <cstdint>
#include <map>
#include <string>

#include "gl/ShaderLibrary.h"

namespace deepimage::gl {

struct ProgramDesc {
  std::string vertex;  // file names; compute alone, or vertex (+ geometry) + fragment
  std::string fragment;
  std::string compute;
  ShaderDefines defines;
  std::string geometry;
};

class ProgramCache {
 public:
  explicit ProgramCache(ShaderLibrary library) : mLibrary(std::move(library)) {}
  ~ProgramCache();
  ProgramCache(const ProgramCache&) = delete;
  ProgramCache& operator=(const ProgramCache&) = delete;

  // The linked program (a GL name); compiled the first time this permutation is asked for.
  uint32_t get(const ProgramDesc& desc);
  size_t size() const { return mPrograms.size(); }
  ShaderLibrary& library() { return mLibrary; }

 private:
  uint32_t compileStage(uint32_t type, const std::string& file, const ShaderDefines& defines);

  ShaderLibrary mLibrary;
  std::map<std::string, uint32_t> mPrograms;
};

}  // namespace deepimage::gl
