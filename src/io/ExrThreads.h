#pragma once
// OpenEXR compresses and decompresses line buffers on its own thread pool, which is empty until
// asked for: one worker per hardware thread, set once for every EXR reader and writer here.
#include <ImfThreading.h>

#include <mutex>
#include <thread>

namespace deepimage::io {

inline void useExrThreads() {
  static std::once_flag once;
  std::call_once(once, [] {
    const unsigned n = std::thread::hardware_concurrency();
    Imf::setGlobalThreadCount(int(n > 0 ? n : 1));
  });
}

}  // namespace deepimage::io
