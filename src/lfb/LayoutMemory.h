#pragma once
// Each LFB layout's memory, part by part, as a function of a captured frame's sizes: said once
// for the CPU layouts (Lfb::memoryFor) and the GL backend. The GPU keeps a few tables the CPU
// does not (per-pixel counts and locks, since its capture has no pixel-per-thread ownership,
// and a prefix scan's total); those parts exist on the GPU side only, and every other part has
// the same name and bytes on both sides.
#include <cstdint>
#include <vector>

#include "deepimage/Lfb.h"

namespace deepimage::lfb {

enum class MemorySide { Cpu, Gpu };

// What a capture knows once it is done; fields a layout does not use stay 0.
struct LayoutSizes {
  LfbLayout layout = LfbLayout::Linearized;
  uint64_t pixels = 0;
  uint64_t stored = 0;         // fragments stored
  uint32_t fragmentBytes = 8;  // sizeof(Fragment); section 3.5 compares 16-byte ones
  uint32_t layers = 0;         // brute force: layers per pixel
  uint32_t pageSize = 0;       // linked pages: fragments per page
  uint64_t capacity = 0;       // linked lists: nodes; linked pages: pages (allocated)
  uint64_t pagesUsed = 0;      // linked pages: pages taken, at most capacity
  uint64_t countSlots = 0;     // coalesced: counts, per tiled pixel in whole blocks
  uint64_t slots = 0;          // coalesced: fragment slots, block padding included
  // A geometry capture (Lfb::setGeometryCapture): one 4-byte normal per fragment slot.
  uint64_t normalSlots = 0;
};

// The parts, in the order both backends report them.
std::vector<MemoryPart> layoutMemory(const LayoutSizes& sizes, MemorySide side);

// All the parts together: what an allocation of these sizes takes (the memory budget's measure).
uint64_t layoutBytes(const LayoutSizes& sizes, MemorySide side);

// The coalesced LFB's count entries: a count per tiled pixel, padded to whole blocks.
uint64_t coalescedCountSlots(int width, int height);

}  // namespace deepimage::lfb
