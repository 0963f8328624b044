// The layered fragment buffer in GLSL behind one interface (thesis section 3.4.2):
//   lfbPixel(coord)           pixel index, row 0 at the top (the CPU's)
//   lfbAdd(pixel, frag)       capture; two-pass layouts count in LFB_PASS 0 and fill in 1
//   lfbCount(pixel)           fragments of a pixel
//   lfbBegin/lfbValid/lfbLoad/lfbNext   iterate a pixel's list in storage order
//   lfbAddress(pixel, i)      random access, for layouts with addressable lists (RBS-G)
// LFB_LAYOUT picks one of the five layouts of Lfb.h (GlShared.h ties the values to its enum).
#include "GlShared.h"
#include "common.glsl"

#ifndef LFB_PASS
#define LFB_PASS 1
#endif

uniform uvec2 uLfbSize;    // width, height in pixels
uniform uint uLfbCapacity;  // linked lists: nodes; linked pages: pages

layout(std430, binding = BINDING_LFB_COUNTS) coherent buffer LfbCounts { uint lfbCounts[]; };
layout(std430, binding = BINDING_LFB_DATA) coherent buffer LfbData { uvec2 lfbData[]; };
// Linearized: offsets; coalesced: block offsets (in rows of 32); linked: head pointers.
layout(std430, binding = BINDING_LFB_OFFSETS) coherent buffer LfbOffsets { uint lfbOffsets[]; };
layout(std430, binding = BINDING_LFB_NEXT) coherent buffer LfbNext { uint lfbNextPointers[]; };
layout(std430, binding = BINDING_LFB_LOCKS) coherent buffer LfbLocks { uint lfbLocks[]; };
#ifndef LFB_GEOMETRY
#define LFB_GEOMETRY 0
#endif
#if LFB_GEOMETRY
// A geometry capture keeps each fragment's octahedral eye-space normal beside it, at the same
// index: lfbAdd stores lfbNormal (the capture sets it first), lfbLoadNormal reads it.
layout(std430, binding = BINDING_LFB_NORMALS) coherent buffer LfbNormals { uint lfbNormals[]; };
uint lfbNormal = 0u;
#define LFB_STORE(index, frag) { lfbData[index] = frag; lfbNormals[index] = lfbNormal; }
#else
#define LFB_STORE(index, frag) lfbData[index] = frag
#endif
#if LFB_LAYOUT == LFB_LINKED_LISTS || LFB_LAYOUT == LFB_LINKED_PAGES
layout(binding = BINDING_LFB_ALLOCATOR, offset = 0) uniform atomic_uint lfbAllocator;
#endif

uint lfbPixel(ivec2 coord) {
  return uint(coord.y) * uLfbSize.x + uint(coord.x);
}

#if LFB_LAYOUT == LFB_COALESCED
// tilesIndex() of src/lfb/TilesIndex.h: 2x8 tiles, blocks of 32 pixels.
uint lfbTiled(uint pixel) {
  uint x = pixel % uLfbSize.x, y = pixel / uLfbSize.x;
  uint paddedWidth = (uLfbSize.x + 1u) / 2u * 2u;
  uint tx = x / 2u, ty = y / 8u;
  return 8u * (ty * paddedWidth + tx * 2u) + (y - ty * 8u) * 2u + (x - tx * 2u);
}
uint lfbCountIndex(uint pixel) { return lfbTiled(pixel); }
#else
uint lfbCountIndex(uint pixel) { return pixel; }
#endif

// Fragments stored for the pixel (brute force: at most its layers, as BruteForceLfb::count).
uint lfbCount(uint pixel) {
#if LFB_LAYOUT == LFB_BRUTE_FORCE
  return min(lfbCounts[pixel], uint(BF_LAYERS));
#else
  return lfbCounts[lfbCountIndex(pixel)];
#endif
}

// ---- capture ----

#if LFB_LAYOUT == LFB_BRUTE_FORCE || LFB_LAYOUT == LFB_LINKED_PAGES
// The pixel's list is updated under a per-pixel lock, taken and released inside one loop
// iteration so that lanes of a SIMD group waiting on each other cannot deadlock.
void lfbLockedAdd(uint pixel, uvec2 frag);
#endif

void lfbAdd(uint pixel, uvec2 frag) {
#if LFB_LAYOUT == LFB_BRUTE_FORCE
  // Full layers keep the nearest fragments, as BruteForceLfb does: replace the farthest.
  lfbLockedAdd(pixel, frag);
#elif LFB_LAYOUT == LFB_LINKED_LISTS
  // A global atomic counter allocates the node, an atomic exchange links it (section 3.2.2).
  // Beyond the capacity the node is only counted: the frame is rendered again, larger.
  atomicAdd(lfbCounts[pixel], 1u);
  uint node = atomicCounterIncrement(lfbAllocator);
  if (node < uLfbCapacity) {
    LFB_STORE(node, frag);
    lfbNextPointers[node] = atomicExchange(lfbOffsets[pixel], node);
  }
#elif LFB_LAYOUT == LFB_LINKED_PAGES
  // Pages of PAGE_SIZE: a writer holding the pixel's semaphore links a new page when the head
  // page is full (section 3.2.3). Every page start is counted, even those that do not fit.
  lfbLockedAdd(pixel, frag);

#elif LFB_LAYOUT == LFB_LINEARIZED
  // Count pass, then a prefix sum into offsets, then this fill pass counting again from zero.
  uint i = atomicAdd(lfbCounts[pixel], 1u);
#if LFB_PASS == 1
  LFB_STORE(lfbOffsets[pixel] + i, frag);
#endif
#elif LFB_LAYOUT == LFB_COALESCED
  // Fragment i of tiled pixel q lives at 32 * blockOffset[q / 32] + q % 32 + 32 * i.
  uint q = lfbTiled(pixel);
  uint i = atomicAdd(lfbCounts[q], 1u);
#if LFB_PASS == 1
  LFB_STORE(32u * lfbOffsets[q / 32u] + q % 32u + 32u * i, frag);
#endif
#endif
}

#if LFB_LAYOUT == LFB_BRUTE_FORCE || LFB_LAYOUT == LFB_LINKED_PAGES
void lfbLockedAdd(uint pixel, uvec2 frag) {
  bool done = false;
  while (!done) {
    if (atomicCompSwap(lfbLocks[pixel], 0u, 1u) != 0u) continue;
    uint n = lfbCounts[pixel];
#if LFB_LAYOUT == LFB_BRUTE_FORCE
    // Full layers keep the nearest fragments, as BruteForceLfb does: replace the farthest.
    uint base = pixel * uint(BF_LAYERS);
    if (n < uint(BF_LAYERS)) {
      LFB_STORE(base + n, frag);
    } else {
      uint farthest = 0u;
      for (uint i = 1u; i < uint(BF_LAYERS); ++i)
        if (keyLess(lfbData[base + farthest], lfbData[base + i])) farthest = i;
      if (keyLess(frag, lfbData[base + farthest])) LFB_STORE(base + farthest, frag);
    }
#else
    // Pages of PAGE_SIZE: the writer holding the pixel's semaphore links a new page when the
    // head page is full (section 3.2.3). Every page start is counted, even one that does not
    // fit: the frame is then rendered again with that many pages.
    uint slot = n % uint(PAGE_SIZE);
    if (slot == 0u) {
      uint page = atomicCounterIncrement(lfbAllocator);
      if (page < uLfbCapacity) {
        lfbNextPointers[page] = lfbOffsets[pixel];
        lfbOffsets[pixel] = page;
      } else {
        lfbOffsets[pixel] = LFB_NULL;
      }
    }
    uint head = lfbOffsets[pixel];
    if (head != LFB_NULL) LFB_STORE(head * uint(PAGE_SIZE) + slot, frag);
#endif
    lfbCounts[pixel] = n + 1u;
    memoryBarrierBuffer();
    atomicExchange(lfbLocks[pixel], 0u);
    done = true;
  }
}
#endif

// ---- reading ----

struct LfbIter {
  uint addr;  // index into lfbData, LFB_NULL at the end
  uint left;  // fragments still to visit
  uint step;  // layout-specific: page slot, or stride
};

LfbIter lfbBegin(uint pixel) {
  LfbIter it;
  it.left = lfbCount(pixel);
#if LFB_LAYOUT == LFB_BRUTE_FORCE
  it.addr = pixel * uint(BF_LAYERS);
  it.step = 1u;
#elif LFB_LAYOUT == LFB_LINKED_LISTS
  it.addr = lfbOffsets[pixel];
  it.step = 0u;
#elif LFB_LAYOUT == LFB_LINKED_PAGES
  // The head page is the newest and may be part full; older pages are full.
  uint inPage = it.left % uint(PAGE_SIZE);
  it.step = inPage == 0u ? uint(PAGE_SIZE) : inPage;  // slots left in this page
  uint head = lfbOffsets[pixel];
  it.addr = head == LFB_NULL ? LFB_NULL : head * uint(PAGE_SIZE);
#elif LFB_LAYOUT == LFB_LINEARIZED
  it.addr = lfbOffsets[pixel];
  it.step = 1u;
#elif LFB_LAYOUT == LFB_COALESCED
  uint q = lfbTiled(pixel);
  it.addr = 32u * lfbOffsets[q / 32u] + q % 32u;
  it.step = 32u;
#endif
  if (it.left == 0u) it.addr = LFB_NULL;
  return it;
}

bool lfbValid(LfbIter it) {
  return it.addr != LFB_NULL && it.left > 0u;
}

uvec2 lfbLoad(LfbIter it) {
  return lfbData[it.addr];
}
#if LFB_GEOMETRY
uint lfbLoadNormal(LfbIter it) {
  return lfbNormals[it.addr];
}
#endif

void lfbNext(inout LfbIter it) {
  --it.left;
#if LFB_LAYOUT == LFB_LINKED_LISTS
  it.addr = lfbNextPointers[it.addr];
#elif LFB_LAYOUT == LFB_LINKED_PAGES
  if (--it.step == 0u) {
    uint page = lfbNextPointers[it.addr / uint(PAGE_SIZE)];
    it.addr = page == LFB_NULL ? LFB_NULL : page * uint(PAGE_SIZE);
    it.step = uint(PAGE_SIZE);
  } else {
    ++it.addr;
  }
#else
  it.addr += it.step;
#endif
}

#if LFB_LAYOUT == LFB_BRUTE_FORCE || LFB_LAYOUT == LFB_LINEARIZED || LFB_LAYOUT == LFB_COALESCED
#define LFB_ADDRESSABLE 1
// Where fragment i of the pixel lies in lfbData.
uint lfbAddress(uint pixel, uint i) {
#if LFB_LAYOUT == LFB_BRUTE_FORCE
  return pixel * uint(BF_LAYERS) + i;
#elif LFB_LAYOUT == LFB_LINEARIZED
  return lfbOffsets[pixel] + i;
#else
  uint q = lfbTiled(pixel);
  return 32u * lfbOffsets[q / 32u] + q % 32u + 32u * i;
#endif
}
#endif
