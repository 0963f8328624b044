// Indices over a 1-D dispatch that GlRenderer spreads across x and y (dispatchLinear), since
// GL promises only 65535 work groups along each axis (Mesa gives exactly that; a 4096x4096
// image has 65536 groups of 256 pixels). Groups past the end of the last row find indices
// beyond the work and return, as a partial last group does.
uint linearGroup() {
  return gl_WorkGroupID.y * gl_NumWorkGroups.x + gl_WorkGroupID.x;
}
// A macro, because gl_WorkGroupSize may only be read after the shader's local_size layout,
// which comes after this file's #include.
#define linearInvocation() (linearGroup() * gl_WorkGroupSize.x + gl_LocalInvocationID.x)
