// Capture, CPU-exact rasterization: the CPU's triangle set-up (TriangleSetup.cpp) once per
// triangle. Window coordinates snapped to 24.8 fixed point, the CPU's culling, vertices ordered
// so the interior is on the positive side, the top-left rule's edge biases, 1/w and depth/w per
// vertex, all passed flat: the fragment shader then evaluates the CPU's edge functions, keeps
// exactly the pixels the CPU covers and interpolates as it does. GL rasterizes the triangle
// grown by a fraction of a pixel, so that every pixel the CPU covers gets an invocation despite
// GL's own snapping and tie rules. Triangles the CPU would clip (near, far, guard band) go
// through GL's own rasterization and interpolation instead.
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

in vec3 vNormal[];
in vec2 vUv[];
in float vDepth[];

out vec3 gNormal;
out vec2 gUv;
out float gDepth;
flat out int gExact;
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
// CPU's. Slivers grow at most kMaxGrowth times.
const float kDilatePixels = 1.0 / 64.0;
const float kMaxGrowth = 4.0;

float lroundCpu(float v) {
  return sign(v) * floor(abs(v) + 0.5);
}

bool needsClip(vec4 c) {
  return c.z + c.w < 0.0 || c.w - c.z < 0.0 || c.x + uGuard.x * c.w < 0.0 ||
         uGuard.x * c.w - c.x < 0.0 || c.y + uGuard.y * c.w < 0.0 || uGuard.y * c.w - c.y < 0.0;
}

// The clip position GL rasterizes for CPU window position (in pixels, y down) at this w; y is
// negated because GL's window y points up (see GlRenderer: lower-left origin, rows flipped).
vec4 toGlClip(vec2 window, vec4 clip) {
  vec2 ndc = vec2(window.x / uViewport.x * 2.0 - 1.0, 1.0 - window.y / uViewport.y * 2.0);
  return vec4(ndc.x * clip.w, -ndc.y * clip.w, clip.z, clip.w);
}

void emitNative() {
  if (uCull != 0) {
    // Facing from the homogeneous determinant: valid before clipping, whatever the signs of w.
    vec4 c0 = gl_in[0].gl_Position, c1 = gl_in[1].gl_Position, c2 = gl_in[2].gl_Position;
    float det = determinant(mat3(c0.xyw, c1.xyw, c2.xyw));
    bool front = det > 0.0;
    if ((uCull == 1 && !front) || (uCull == 2 && front)) return;
  }
  gExact = 0;
  for (int i = 0; i < 3; ++i) {
    gl_Position = vec4(gl_in[i].gl_Position.x, -gl_in[i].gl_Position.y, gl_in[i].gl_Position.zw);
    gNormal = vNormal[i];
    gUv = vUv[i];
    gDepth = vDepth[i];
    EmitVertex();
  }
  EndPrimitive();
}

void main() {
  ivec3 x, y;
  vec3 invW;
  for (int i = 0; i < 3; ++i) {
    vec4 c = gl_in[i].gl_Position;
    if (needsClip(c)) {
      emitNative();
      return;
    }
    precise float iw = 1.0 / c.w;
    precise float ndcX = c.x * iw;
    precise float ndcY = c.y * iw;
    precise float wx = (ndcX * 0.5 + 0.5) * uViewport.x;
    precise float wy = (0.5 - ndcY * 0.5) * uViewport.y;
    precise float sx = wx * 256.0;
    precise float sy = wy * 256.0;
    x[i] = int(lroundCpu(sx));
    y[i] = int(lroundCpu(sy));
    invW[i] = iw;
  }
  double area =
      double(x[1] - x[0]) * double(y[2] - y[0]) - double(y[1] - y[0]) * double(x[2] - x[0]);
  if (area == 0.0lf) return;  // degenerate once snapped: the CPU drops it
  // GL's counter-clockwise front faces have negative area once y points down.
  bool front = area < 0.0lf;
  if ((uCull == 1 && !front) || (uCull == 2 && front)) return;
  // The CPU swaps vertices 1 and 2 of those, so the interior is on the positive side.
  ivec3 order = front ? ivec3(0, 2, 1) : ivec3(0, 1, 2);
  gExact = 1;
  gX = ivec3(x[order.x], x[order.y], x[order.z]);
  gY = ivec3(y[order.x], y[order.y], y[order.z]);
  for (int i = 0; i < 3; ++i) {
    int a = (i + 1) % 3, b = (i + 2) % 3;
    int dx = gX[b] - gX[a], dy = gY[b] - gY[a];
    // Top-left rule: top edges run in +x, left edges in -y (y down).
    gBias[i] = ((dy == 0 && dx > 0) || dy < 0) ? 0 : 1;
  }
  gInvW = vec3(invW[order.x], invW[order.y], invW[order.z]);
  precise vec3 depthW = vec3(vDepth[order.x], vDepth[order.y], vDepth[order.z]) * gInvW;
  gDepthW = depthW;
  gUv0 = vUv[order.x];
  gUv1 = vUv[order.y];
  gUv2 = vUv[order.z];
  gN0 = vNormal[order.x];
  gN1 = vNormal[order.y];
  gN2 = vNormal[order.z];

  // Grow the triangle about its incentre: every edge moves out by the same distance.
  vec2 p[3];
  for (int i = 0; i < 3; ++i) p[i] = vec2(float(x[i]), float(y[i])) / 256.0;
  float la = distance(p[1], p[2]), lb = distance(p[2], p[0]), lc = distance(p[0], p[1]);
  float perimeter = la + lb + lc;
  vec2 incentre = (la * p[0] + lb * p[1] + lc * p[2]) / perimeter;
  float inradius = abs(float(area)) / 65536.0 / perimeter;
  float growth = min((inradius + kDilatePixels) / max(inradius, 1e-20), kMaxGrowth);
  for (int i = 0; i < 3; ++i) {
    gl_Position = toGlClip(incentre + (p[i] - incentre) * growth, gl_in[i].gl_Position);
    gNormal = vNormal[i];
    gUv = vUv[i];
    gDepth = vDepth[i];
    EmitVertex();
  }
  EndPrimitive();
}
