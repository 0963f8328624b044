#pragma once
// HFR's disc (thesis section 8.5.1): 16 bytes a disc as stored in the pyramids, and the float
// form the merges and the compositing work in. Colour is straight linear RGB in half floats
// (HDR survives); the weight is stored relative to the cell's area so a half float holds it at
// every level; the position is relative to its cell, 12 bits an axis.
#include <cstdint>
#include <glm/glm.hpp>
#include <glm/gtc/packing.hpp>

namespace deepimage::dof {

struct Disc {
  float depth = 0.0f;     // eye-space u; 0 ends a cell's list early (weight 0 too)
  uint16_t rgb[3] = {};   // half floats, straight linear colour
  uint16_t weight = 0;    // half float: merged fragment count / (cell side)^2
  uint32_t alphaPos = 0;  // alpha unorm8 | x 12 bits | y 12 bits (fractions of the cell)
};
static_assert(sizeof(Disc) == 16);

struct WorkDisc {
  float depth = 0.0f;
  glm::vec4 rgba{0.0f};  // straight, linear
  glm::vec2 pos{0.0f};   // image pixels, (0,0) the top-left corner of the image
  float weight = 0.0f;   // fragments merged into it
};

inline Disc pack(const WorkDisc& d, glm::vec2 cellOrigin, float cellSide) {
  Disc out;
  out.depth = d.depth;
  for (int c = 0; c < 3; ++c) out.rgb[c] = glm::packHalf1x16(d.rgba[c]);
  out.weight = glm::packHalf1x16(d.weight / (cellSide * cellSide));
  const glm::vec2 f = glm::clamp((d.pos - cellOrigin) / cellSide, 0.0f, 1.0f);
  const auto q12 = [](float v) { return uint32_t(glm::min(v * 4096.0f + 0.5f, 4095.0f)); };
  const uint32_t a = uint32_t(glm::clamp(d.rgba.a, 0.0f, 1.0f) * 255.0f + 0.5f);
  out.alphaPos = a | (q12(f.x) << 8) | (q12(f.y) << 20);
  return out;
}

// The position alone: the compositing pass tests coverage before it unpacks anything else.
inline glm::vec2 unpackPosition(const Disc& d, glm::vec2 cellOrigin, float cellSide) {
  const float fx = float((d.alphaPos >> 8) & 0xfff) / 4096.0f;
  const float fy = float(d.alphaPos >> 20) / 4096.0f;
  return cellOrigin + glm::vec2(fx, fy) * cellSide;
}

inline WorkDisc unpack(const Disc& d, glm::vec2 cellOrigin, float cellSide) {
  WorkDisc out;
  out.depth = d.depth;
  out.rgba = {glm::unpackHalf1x16(d.rgb[0]), glm::unpackHalf1x16(d.rgb[1]),
              glm::unpackHalf1x16(d.rgb[2]), float(d.alphaPos & 0xff) * (1.0f / 255.0f)};
  out.weight = glm::unpackHalf1x16(d.weight) * cellSide * cellSide;
  // Steps of 1/4096 of the cell: a pixel centre (half a cell at level 0) comes back exact.
  const float fx = float((d.alphaPos >> 8) & 0xfff) / 4096.0f;
  const float fy = float(d.alphaPos >> 20) / 4096.0f;
  out.pos = cellOrigin + glm::vec2(fx, fy) * cellSide;
  return out;
}

}  // namespace deepimage::dof
