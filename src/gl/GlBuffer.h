#pragma once
// A GL buffer that grows to what a frame needs and is kept across frames.
#include <epoxy/gl.h>

#include <algorithm>
#include <cstdint>
#include <string>

#include "deepimage/Error.h"

namespace deepimage::gl {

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

}  // namespace deepimage::gl
