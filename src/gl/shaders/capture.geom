// Capture, CPU-exact rasterization: the CPU's clipping (Clipper.cpp) and triangle set-up
// (TriangleSetup.cpp) once per triangle, in its order of operations without fused
// multiply-adds. Triangles wholly outside the viewport are dropped; those crossing the near or
// far plane or the guard band are clipped in clip space and fanned, as the CPU does. Each
// resulting triangle is snapped to the CPU's sub-pixel grid (SUBPIXEL), culled by the CPU's
// rule, ordered so the interior is on the positive side, and its edge biases (top-left rule), 1/w and depth/w per
// vertex are passed flat: the fragment shader evaluates the CPU's edge functions, keeps exactly
// the pixels the CPU covers and interpolates as it does. GL rasterizes each triangle grown by a
// fraction of a pixel, so that every pixel the CPU covers gets an invocation despite GL's own
// snapping and tie rules.
layout(triangles) in;
layout(triangle_strip, max_vertices = 28) out;  // 7 triangles of a clipped polygon, 4 each at most

in vec3 vNormal[];
in vec2 vUv[];
in float vDepth[];

flat out ivec3 gX;
flat out ivec3 gY;
flat out ivec3 gBias;
flat out vec3 gInvW;
flat out vec3 gDepthW;
flat out vec2 gUv0, gUv1, gUv2;
flat out vec3 gN0, gN1, gN2;

uniform vec2 uViewport;  // width, height
uniform vec2 uGuard;     // guard band as a multiple of the half viewport
uniform int uCull;       // 0 none, 1 back, 2 front

// How far each edge moves out, in pixels: beyond any difference between GL's snapping and the
// CPU's. Slivers grow at most kMaxGrowth times; past that GL rasterizes their bounding box.
const float kDilatePixels = 1.0 / 64.0;
const float kMaxGrowth = 4.0;

struct ClipVertex {
  vec4 clip;
  vec3 normal;
  vec2 uv;
  float depth;
};

// Clipper.cpp's planes, in its bit order: near, far, left, right, bottom, top.
float planeDistance(int plane, vec4 c, vec2 guard) {
  precise float d;
  if (plane == 0) d = c.z + c.w;
  else if (plane == 1) d = c.w - c.z;
  else if (plane == 2) d = c.x + guard.x * c.w;
  else if (plane == 3) d = guard.x * c.w - c.x;
  else if (plane == 4) d = c.y + guard.y * c.w;
  else d = guard.y * c.w - c.y;
  return d;
}

uint outcode(vec4 c, vec2 guard) {
  uint code = 0u;
  for (int plane = 0; plane < 6; ++plane)
    if (planeDistance(plane, c, guard) < 0.0) code |= 1u << uint(plane);
  return code;
}

ClipVertex lerpVertex(ClipVertex a, ClipVertex b, float t) {
  ClipVertex r;
  precise vec4 clip = a.clip + (b.clip - a.clip) * t;
  precise vec3 normal = a.normal + (b.normal - a.normal) * t;
  precise vec2 uv = a.uv + (b.uv - a.uv) * t;
  precise float depth = a.depth + (b.depth - a.depth) * t;
  r.clip = clip;
  r.normal = normal;
  r.uv = uv;
  r.depth = depth;
  return r;
}

// std::lround: halves away from zero. Not floor(abs(v) + 0.5): that sum rounds, up to the
// next even integer past 2^23 (sub-pixel positions beyond 512 pixels, in the guard band) and
// to 1 for 0.49999997.
float lroundCpu(float v) {
  float a = abs(v);
  precise float whole = floor(a);
  precise float frac = a - whole;  // exact
  precise float up = whole + 1.0;  // exact: a < 2^24 whenever frac > 0
  return sign(v) * (frac >= 0.5 ? up : whole);
}

// The clip position GL rasterizes for CPU window position (in pixels, y down) at this w; y is
// negated because GL's window y points up (see GlRenderer: lower-left origin, rows flipped).
vec4 toGlClip(vec2 window, vec4 clip) {
  vec2 ndc = vec2(window.x / uViewport.x * 2.0 - 1.0, 1.0 - window.y / uViewport.y * 2.0);
  return vec4(ndc.x * clip.w, -ndc.y * clip.w, clip.z, clip.w);
}

// TriangleSetup.cpp's setupTriangle, then the grown triangle for GL to rasterize.
void emitTriangle(ClipVertex v[3]) {
  ivec3 x, y;
  vec3 invW;
  for (int i = 0; i < 3; ++i) {
    vec4 c = v[i].clip;
    // GLSL's float division need not round correctly (llvmpipe's does not): through double.
    precise float iw = float(1.0lf / double(c.w));
    precise float ndcX = c.x * iw;
    precise float ndcY = c.y * iw;
    precise float wx = (ndcX * 0.5 + 0.5) * uViewport.x;
    precise float wy = (0.5 - ndcY * 0.5) * uViewport.y;
    precise float sx = wx * float(SUBPIXEL);
    precise float sy = wy * float(SUBPIXEL);
    x[i] = int(lroundCpu(sx));
    y[i] = int(lroundCpu(sy));
    invW[i] = iw;
  }
  // Twice the signed area as the CPU's int64, (hi, lo): with 14 sub-pixel bits the products pass
  // 2^53, so a double could call a sliver degenerate that the CPU keeps.
  int h1, l1, h2, l2;
  imulExtended(x[1] - x[0], y[2] - y[0], h1, l1);
  imulExtended(y[1] - y[0], x[2] - x[0], h2, l2);
  uint borrow;
  uint areaLo = usubBorrow(uint(l1), uint(l2), borrow);
  int areaHi = h1 - h2 - int(borrow);
  if (areaHi == 0 && areaLo == 0u) return;  // degenerate once snapped: the CPU drops it
  double area = double(areaHi) * 4294967296.0lf + double(areaLo);
  // GL's counter-clockwise front faces have negative area once y points down.
  bool front = areaHi < 0;
  if ((uCull == 1 && !front) || (uCull == 2 && front)) return;
  // The CPU swaps vertices 1 and 2 of those, so the interior is on the positive side.
  ivec3 order = front ? ivec3(0, 2, 1) : ivec3(0, 1, 2);
  ivec3 X = ivec3(x[order.x], x[order.y], x[order.z]);
  ivec3 Y = ivec3(y[order.x], y[order.y], y[order.z]);
  ivec3 bias;
  for (int i = 0; i < 3; ++i) {
    int a = (i + 1) % 3, b = (i + 2) % 3;
    int dx = X[b] - X[a], dy = Y[b] - Y[a];
    // Top-left rule: top edges run in +x, left edges in -y (y down).
    bias[i] = ((dy == 0 && dx > 0) || dy < 0) ? 0 : 1;
  }
  vec3 iw = vec3(invW[order.x], invW[order.y], invW[order.z]);
  precise vec3 depthW = vec3(v[order.x].depth, v[order.y].depth, v[order.z].depth) * iw;

  // Grow the triangle about its incentre: every edge moves out by the same distance.
  vec2 p[3];
  for (int i = 0; i < 3; ++i) p[i] = vec2(float(x[i]), float(y[i])) / float(SUBPIXEL);
  float la = distance(p[1], p[2]), lb = distance(p[2], p[0]), lc = distance(p[0], p[1]);
  float perimeter = la + lb + lc;
  vec2 incentre = (la * p[0] + lb * p[1] + lc * p[2]) / perimeter;
  float inradius = abs(float(area)) / (float(SUBPIXEL) * float(SUBPIXEL)) / perimeter;
  float growth = (inradius + kDilatePixels) / max(inradius, 1e-20);
  // A sliver (a triangle the CPU keeps even though it is thinner than GL's own 1/256-pixel
  // snapping can see) would need to grow without bound: GL rasterizes its bounding box instead,
  // a pixel wider on each side, and the fragment shader keeps the CPU's pixels of it.
  bool box = growth > kMaxGrowth;
  vec2 lo = max(min(min(p[0], p[1]), p[2]) - 1.0, vec2(0.0));
  vec2 hi = min(max(max(p[0], p[1]), p[2]) + 1.0, uViewport);
  for (int i = 0; i < (box ? 4 : 3); ++i) {
    // Flat outputs are set for every vertex: whichever is the provoking one carries them.
    gX = X;
    gY = Y;
    gBias = bias;
    gInvW = iw;
    gDepthW = depthW;
    gUv0 = v[order.x].uv;
    gUv1 = v[order.y].uv;
    gUv2 = v[order.z].uv;
    gN0 = v[order.x].normal;
    gN1 = v[order.y].normal;
    gN2 = v[order.z].normal;
    if (box)
      gl_Position = toGlClip(vec2((i & 1) == 0 ? lo.x : hi.x, i < 2 ? lo.y : hi.y),
                             vec4(0.0, 0.0, 0.0, 1.0));
    else
      gl_Position = toGlClip(incentre + (p[i] - incentre) * growth, v[i].clip);
    EmitVertex();
  }
  EndPrimitive();
}

void main() {
  ClipVertex src[9];
  for (int i = 0; i < 3; ++i) {
    src[i].clip = gl_in[i].gl_Position;
    src[i].normal = vNormal[i];
    src[i].uv = vUv[i];
    src[i].depth = vDepth[i];
  }
  // Outside the viewport altogether: rejected. Inside the guard band: whole.
  if ((outcode(src[0].clip, vec2(1.0)) & outcode(src[1].clip, vec2(1.0)) &
       outcode(src[2].clip, vec2(1.0))) != 0u)
    return;
  uint mask = outcode(src[0].clip, uGuard) | outcode(src[1].clip, uGuard) |
              outcode(src[2].clip, uGuard);
  int count = 3;
  // Sutherland-Hodgman in clip space, interpolating from the inside vertex as the CPU does.
  ClipVertex dst[9];
  for (int plane = 0; plane < 6 && count > 0; ++plane) {
    if ((mask & (1u << uint(plane))) == 0u) continue;
    int n = 0;
    for (int i = 0; i < count; ++i) {
      ClipVertex a = src[i];
      ClipVertex b = src[(i + 1) % count];
      float da = planeDistance(plane, a.clip, uGuard);
      float db = planeDistance(plane, b.clip, uGuard);
      if (da >= 0.0) dst[n++] = a;
      if ((da >= 0.0) != (db >= 0.0)) {
        precise float denomA = da - db;
        precise float denomB = db - da;
        // Divisions in double round to the same float as the CPU's.
        dst[n++] = da >= 0.0 ? lerpVertex(a, b, float(double(da) / double(denomA)))
                             : lerpVertex(b, a, float(double(db) / double(denomB)));
      }
    }
    count = n;
    for (int i = 0; i < count; ++i) src[i] = dst[i];
  }
  ClipVertex t[3];
  for (int i = 1; i + 1 < count; ++i) {
    t[0] = src[0];
    t[1] = src[i];
    t[2] = src[i + 1];
    emitTriangle(t);
  }
}
