#include "GlTestSupport.h"

#include <memory>

namespace deepimage::test {

GlRenderer& sharedGlRenderer() {
  static std::unique_ptr<GlRenderer> renderer;
  if (!renderer) renderer = std::make_unique<GlRenderer>();
  return *renderer;
}

}  // namespace deepimage::test
