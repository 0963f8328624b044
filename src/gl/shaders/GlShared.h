// What C++ and GLSL must agree on, said once: buffer binding points, the values of the
// LFB_LAYOUT, SORT, SHADING and COMPOSITE defines, and the std430 structs both sides read.
// Shaders include it as "GlShared.h" (ShaderLibrary drops the C++ sections); C++ includes it
// as "gl/shaders/GlShared.h", where static_asserts tie each value to its C++ enum and each
// struct to its std430 offsets.
#ifdef __cplusplus
#pragma once
#include <cstddef>
#include <cstdint>

#include "deepimage/Fragment.h"
#include "deepimage/Lfb.h"
#include "deepimage/Rasterizer.h"
#include "deepimage/Technique.h"
#include "lfb/TilesIndex.h"

namespace deepimage::gl {
using uint = std::uint32_t;
#endif

// Shader storage buffer bindings. The prefix sum and the coalesced block max run between
// capture passes over bindings 0 to 2, so the LFB is bound again after them.
#define BINDING_LFB_COUNTS 0
#define BINDING_LFB_DATA 1
#define BINDING_LFB_OFFSETS 2  // linearized: offsets; coalesced: block offsets; linked: heads
#define BINDING_LFB_NEXT 3
#define BINDING_LFB_LOCKS 4
#define BINDING_SCAN_IN 0
#define BINDING_SCAN_OUT 1
#define BINDING_SCAN_SUMS 2
#define BINDING_BLOCK_MAX 1  // block_max.comp's output; its input is BINDING_LFB_COUNTS
#define BINDING_EXPORT_OFFSETS 5
#define BINDING_EXPORT_DATA 6
#define BINDING_TEXELS 7
#define BINDING_TEXTURE_LEVELS 8
#define BINDING_PRESORT_OFFSETS 9
#define BINDING_PRESORT_KEYS 10
#define BINDING_PRESORT_PERM 11
#define BINDING_PRESORT_STATS 12
#define BINDING_INTERVAL_PIXELS 13
#define BINDING_INTERVAL_CURSORS 14
#define BINDING_COUNT_SUMMARY 15
// A geometry capture's normal per fragment, at its fragment's index (LFB_GEOMETRY), and
// lfb_export.comp's copy of them.
#define BINDING_LFB_NORMALS 16
#define BINDING_EXPORT_NORMALS 17
// Other binding points: the one uniform block, atomic counter buffer and image.
#define BINDING_SRGB_TABLES 0    // uniform block
#define BINDING_LFB_ALLOCATOR 0  // atomic counter buffer
#define BINDING_RESOLVE_IMAGE 0  // image unit of the compute resolve

// LFB_LAYOUT: LfbLayout's values.
#define LFB_BRUTE_FORCE 0
#define LFB_LINKED_LISTS 1
#define LFB_LINKED_PAGES 2
#define LFB_LINEARIZED 3
#define LFB_COALESCED 4
#define LFB_NULL 0xffffffffu  // the end of a linked list or page chain
#define LFB_BLOCK_PIXELS 32   // the coalesced LFB's blocks (lfb::kBlockPixels)

// SORT: the GL's sort kernels, SortKind's values (std::sort and vqsort are CPU only).
#define SORT_IS 0
#define SORT_IMS 1
#define SORT_RBS_L 2
#define SORT_RBS_G 3

// SHADING: Shading's values.
#define SHADING_LIT 0
#define SHADING_UNLIT 1
#define SHADING_UV 2
#define SHADING_NORMAL 3
#define SHADING_CONSTANT 4

// COMPOSITE: CompositeOperator's values.
#define COMPOSITE_OVER 0
#define COMPOSITE_UNDER 1

// count_summary.comp's results (a std430 buffer): 64-bit totals as low, high words.
#define SUMMARY_INTERVALS 32
struct CountSummary {
  uint peak;             // of the stored counts, before the cap
  uint pixels;           // with at least one fragment
  uint overLayers;       // pixels that counted more than the brute force's layers
  uint overCap;          // pixels beyond the cap
  uint stored[2];        // fragments stored
  uint counted[2];       // fragments counted (brute force: before its layers)
  uint droppedByCap[2];  // fragments beyond the cap
  uint pad[2];
  uint intervals[SUMMARY_INTERVALS];  // BMA's histogram of the capped counts
};

#ifdef __cplusplus
inline std::uint64_t wide(const uint (&words)[2]) {
  return std::uint64_t(words[1]) << 32 | words[0];
}

static_assert(LFB_BRUTE_FORCE == int(LfbLayout::BruteForce));
static_assert(LFB_LINKED_LISTS == int(LfbLayout::LinkedLists));
static_assert(LFB_LINKED_PAGES == int(LfbLayout::LinkedPages));
static_assert(LFB_LINEARIZED == int(LfbLayout::Linearized));
static_assert(LFB_COALESCED == int(LfbLayout::Coalesced));
static_assert(LFB_BLOCK_PIXELS == lfb::kBlockPixels);
static_assert(SORT_IS == int(SortKind::Insertion));
static_assert(SORT_IMS == int(SortKind::InsertionMerge));
static_assert(SORT_RBS_L == int(SortKind::RegisterBlockLocal));
static_assert(SORT_RBS_G == int(SortKind::RegisterBlockGlobal));
static_assert(SHADING_LIT == int(Shading::Lit));
static_assert(SHADING_UNLIT == int(Shading::Unlit));
static_assert(SHADING_UV == int(Shading::Uv));
static_assert(SHADING_NORMAL == int(Shading::Normal));
static_assert(SHADING_CONSTANT == int(Shading::Constant));
static_assert(COMPOSITE_OVER == int(CompositeOperator::Over));
static_assert(COMPOSITE_UNDER == int(CompositeOperator::Under));
// A fragment is a uvec2 in GLSL (lfbData, exportData; x = RGBA8, y = depth): the CPU's Fragment.
static_assert(sizeof(Fragment) == 8 && offsetof(Fragment, rgba) == 0 &&
              offsetof(Fragment, depth) == 4);
// std430: uint and uint[] members at 4-byte strides, no padding.
static_assert(offsetof(CountSummary, overCap) == 12);
static_assert(offsetof(CountSummary, stored) == 16);
static_assert(offsetof(CountSummary, droppedByCap) == 32);
static_assert(offsetof(CountSummary, intervals) == 48);
static_assert(sizeof(CountSummary) == 48 + 4 * SUMMARY_INTERVALS);

}  // namespace deepimage::gl
#endif
