#pragma once
// One GL context for the whole test binary (creating one costs a few hundred milliseconds on
// llvmpipe). Tests fail, never skip, when no context can be made: CI has llvmpipe.
#include "deepimage/GlRenderer.h"

namespace deepimage::test {

// Throws Error (failing the test) when there is no headless OpenGL 4.5 context.
GlRenderer& sharedGlRenderer();

}  // namespace deepimage::test
