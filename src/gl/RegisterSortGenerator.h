#pragma once
// The register sort of thesis listing 5.5, generated as unrolled GLSL: a block of up to k
// fragments is loaded into k named registers and sorted by an insertion network whose loops are
// fully unrolled, so the registers are never indexed dynamically (which would spill them to
// local memory). Each insertion step runs only when the block holds that many fragments.
#include <string>

namespace deepimage::gl {

// GLSL defining rsSortBlock(uint base, uint n), 1 <= n <= k, through the RS_LOAD(i) and
// RS_STORE(i, v) macros, for k in {1, 2, 4, 8, 16, 32}, chosen by RS_BLOCK.
std::string generateRegisterSort();
inline constexpr const char* kRegisterSortFile = "register_sort.glsl";

}  // namespace deepimage::gl
