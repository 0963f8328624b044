#pragma once
// A rectangle of pixels as OpenEXR's Imath::Box2i has it: min and max both inclusive, x to the
// right and y down (row minY at the top). A w x h image at the origin is (0,0)-(w-1,h-1).
// OpenEXR files carry two: the data window, where the file's pixels are, and the display
// window, the frame they belong to; the data window may be smaller, larger or offset.
#include <algorithm>
#include <cstdint>
#include <string>

namespace deepimage {

struct PixelWindow {
  int minX = 0;
  int minY = 0;
  int maxX = -1;  // the default window is empty
  int maxY = -1;

  static PixelWindow ofSize(int width, int height) { return {0, 0, width - 1, height - 1}; }
  // Sides as 64-bit numbers: a window from a file may span more than INT_MAX pixels.
  int64_t width64() const { return std::max<int64_t>(0, int64_t(maxX) - minX + 1); }
  int64_t height64() const { return std::max<int64_t>(0, int64_t(maxY) - minY + 1); }
  int width() const { return int(width64()); }
  int height() const { return int(height64()); }
  bool empty() const { return maxX < minX || maxY < minY; }
  bool contains(int x, int y) const { return x >= minX && x <= maxX && y >= minY && y <= maxY; }
  friend bool operator==(const PixelWindow&, const PixelWindow&) = default;
};

// The smallest window holding both; an empty window adds nothing.
inline PixelWindow unionOf(const PixelWindow& a, const PixelWindow& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  return {std::min(a.minX, b.minX), std::min(a.minY, b.minY), std::max(a.maxX, b.maxX),
          std::max(a.maxY, b.maxY)};
}

inline PixelWindow intersectionOf(const PixelWindow& a, const PixelWindow& b) {
  return {std::max(a.minX, b.minX), std::max(a.minY, b.minY), std::min(a.maxX, b.maxX),
          std::min(a.maxY, b.maxY)};
}

// "(131,170)-(894,575) 764x406", the form `deepimage info` prints.
inline std::string describe(const PixelWindow& w) {
  return "(" + std::to_string(w.minX) + "," + std::to_string(w.minY) + ")-(" +
         std::to_string(w.maxX) + "," + std::to_string(w.maxY) + ") " +
         std::to_string(w.width64()) + "x" + std::to_string(w.height64());
}

}  // namespace deepimage
