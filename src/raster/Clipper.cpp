#include "raster/Clipper.h"

#include <utility>

namespace deepimage::raster {
namespace {

// Signed distance to a plane: inside where it is >= 0.
float planeDistance(uint32_t plane, const glm::vec4& c, float gx, float gy) {
  switch (plane) {
    case kNear: return c.z + c.w;
    case kFar: return c.w - c.z;
    case kLeft: return c.x + gx * c.w;
    case kRight: return gx * c.w - c.x;
    case kBottom: return c.y + gy * c.w;
    default: return gy * c.w - c.y;
  }
}

ClipVertex lerp(const ClipVertex& a, const ClipVertex& b, float t) {
  return {a.clip + (b.clip - a.clip) * t, a.normal + (b.normal - a.normal) * t,
          a.uv + (b.uv - a.uv) * t, a.eyeDepth + (b.eyeDepth - a.eyeDepth) * t};
}

}  // namespace

int clipTriangle(const ClipVertex in[3], uint32_t mask, float guardX, float guardY,
                 ClipVertex out[kMaxClipVertices]) {
  ClipVertex bufferA[kMaxClipVertices], bufferB[kMaxClipVertices];
  ClipVertex* src = bufferA;
  ClipVertex* dst = bufferB;
  int count = 3;
  for (int i = 0; i < 3; ++i) src[i] = in[i];
  for (uint32_t plane = kNear; plane <= kTop && count > 0; plane <<= 1) {
    if (!(mask & plane)) continue;
    int n = 0;
    for (int i = 0; i < count; ++i) {
      const ClipVertex& a = src[i];
      const ClipVertex& b = src[(i + 1) % count];
      const float da = planeDistance(plane, a.clip, guardX, guardY);
      const float db = planeDistance(plane, b.clip, guardX, guardY);
      if (da >= 0.0f) dst[n++] = a;
      // Always interpolate from the inside vertex so that both triangles sharing a cut edge
      // compute the same new vertex, bit for bit.
      if ((da >= 0.0f) != (db >= 0.0f)) {
        dst[n++] = da >= 0.0f ? lerp(a, b, da / (da - db)) : lerp(b, a, db / (db - da));
      }
    }
    count = n;
    std::swap(src, dst);
  }
  for (int i = 0; i < count; ++i) out[i] = src[i];
  return count;
}

}  // namespace deepimage::raster
