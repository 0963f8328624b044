// Capture, CPU-exact interpolation: the CPU's triangle set-up (TriangleSetup.cpp) once per
// triangle. Window coordinates snapped to 24.8 fixed point, vertices ordered so the interior is
// on the positive side, 1/w and depth/w per vertex, all passed flat so that the fragment shader
// evaluates the CPU's edge functions and perspective division exactly. Triangles the CPU would
// clip (near, far, guard band) keep GL's own interpolation.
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
flat out vec3 gInvW;
flat out vec3 gDepthW;
flat out vec2 gUv0, gUv1, gUv2;
flat out vec3 gN0, gN1, gN2;

uniform vec2 uViewport;  // width, height
uniform vec2 uGuard;     // guard band as a multiple of the half viewport

float lroundCpu(float v) {
  return sign(v) * floor(abs(v) + 0.5);
}

bool needsClip(vec4 c) {
  return c.z + c.w < 0.0 || c.w - c.z < 0.0 || c.x + uGuard.x * c.w < 0.0 ||
         uGuard.x * c.w - c.x < 0.0 || c.y + uGuard.y * c.w < 0.0 || uGuard.y * c.w - c.y < 0.0;
}

void main() {
  int exact = 1;
  ivec3 x, y;
  vec3 invW;
  for (int i = 0; i < 3; ++i) {
    vec4 c = gl_in[i].gl_Position;
    if (needsClip(c)) exact = 0;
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
  // GL's counter-clockwise front faces have negative area once y points down; the CPU swaps
  // vertices 1 and 2 of those.
  double area = double(x[1] - x[0]) * double(y[2] - y[0]) - double(y[1] - y[0]) * double(x[2] - x[0]);
  ivec3 order = area < 0.0lf ? ivec3(0, 2, 1) : ivec3(0, 1, 2);
  gExact = exact;
  gX = ivec3(x[order.x], x[order.y], x[order.z]);
  gY = ivec3(y[order.x], y[order.y], y[order.z]);
  gInvW = vec3(invW[order.x], invW[order.y], invW[order.z]);
  precise vec3 depthW = vec3(vDepth[order.x], vDepth[order.y], vDepth[order.z]) * gInvW;
  gDepthW = depthW;
  gUv0 = vUv[order.x];
  gUv1 = vUv[order.y];
  gUv2 = vUv[order.z];
  gN0 = vNormal[order.x];
  gN1 = vNormal[order.y];
  gN2 = vNormal[order.z];
  for (int i = 0; i < 3; ++i) {
    gl_Position = gl_in[i].gl_Position;
    gNormal = vNormal[i];
    gUv = vUv[i];
    gDepth = vDepth[i];
    EmitVertex();
  }
  EndPrimitive();
}
