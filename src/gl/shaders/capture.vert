// Capture: transforms as the CPU's TriangleSetup does, in glm's order of operations and with
// `precise` (no fused multiply-adds), so that clip coordinates and eye depths are the CPU's to
// the bit: clip = (viewProj * model) * p, eye depth = -(view * model * p).z.
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;

uniform mat4 uModelViewProj;
uniform mat4 uModelView;
uniform mat3 uNormalMatrix;

out vec3 vNormal;
out vec2 vUv;
out float vDepth;

// glm's mat4 * vec4: (m0 x + m1 y) + (m2 z + m3 w).
vec4 glmTransform(mat4 m, vec4 v) {
  precise vec4 a = m[0] * v.x + m[1] * v.y;
  precise vec4 b = m[2] * v.z + m[3] * v.w;
  precise vec4 r = a + b;
  return r;
}

void main() {
  vec4 p = vec4(aPosition, 1.0);
  // The CPU's clip position; the geometry shader (or, without EXACT_RASTER, the line below)
  // flips y for GL's lower-left window origin.
  gl_Position = glmTransform(uModelViewProj, p);
#if !EXACT_RASTER
  gl_Position.y = -gl_Position.y;
#endif
  precise float depth = -glmTransform(uModelView, p).z;
  vDepth = depth;
  precise vec3 n = uNormalMatrix[0] * aNormal.x + uNormalMatrix[1] * aNormal.y +
                   uNormalMatrix[2] * aNormal.z;
  vNormal = n;
  vUv = aUv;
}
