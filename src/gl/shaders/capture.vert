// Capture: transforms as the CPU's TriangleSetup does (clip = (viewProj * model) * p, eye depth
// = -(view * model * p).z, normal = normal matrix * n), nothing else.
layout(location = 0) in vec3 aPosition;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec2 aUv;

uniform mat4 uModelViewProj;
uniform mat4 uModelView;
uniform mat3 uNormalMatrix;

out vec3 vNormal;
out vec2 vUv;
out float vDepth;

void main() {
  vec4 p = vec4(aPosition, 1.0);
  gl_Position = uModelViewProj * p;
  vDepth = -(uModelView * p).z;
  vNormal = uNormalMatrix * aNormal;
  vUv = aUv;
}
