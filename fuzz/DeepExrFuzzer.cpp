// libFuzzer target for the deep OpenEXR reader: whatever the bytes, readDeepExr returns a
// DeepImage or throws deepimage::Error; it never crashes, hangs or allocates without bound
// (AddressSanitizer's allocation limit turns the last into a failure).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "deepimage/DeepExr.h"
#include "deepimage/Error.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  // The reader takes a path, as users give it: each input goes through a file.
  static const std::string path = "/tmp/deepimage-fuzz-" + std::to_string(getpid()) + ".exr";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data, 1, size, f);
  std::fclose(f);
  try {
    deepimage::DeepReadReport report;
    const deepimage::DeepImage image = deepimage::readDeepExr(path, &report);
    (void)image.fragmentCount();
  } catch (const deepimage::Error&) {
    // A clear error is the expected answer to a bad file.
  }
  return 0;
}
