#pragma once
// Smooth normals for meshes that come without them, the same whatever order the faces are in:
// each corner's normal sums the angle-weighted unit normals of the faces around its position
// (within a crease angle of its own face), in an order fixed by the values alone.
#include "deepimage/Scene.h"

namespace deepimage::detail {

// Faces meeting at more than this angle keep a crease (flat shading across the edge).
inline constexpr double kCreaseDegrees = 60.0;

// Fills mesh.normals (one per vertex), splitting vertices whose corners need different
// normals. Positions that compare equal are one point, whatever their vertex index (a vertex
// duplicated for a uv seam still shades smoothly).
void generateNormals(Mesh& mesh, double creaseDegrees = kCreaseDegrees);

// Merges vertices whose position, normal and uv are equal to the bit. For OBJ, whose corners
// assimp reads as separate vertices: its JoinIdenticalVertices merges within an epsilon and
// keeps whichever vertex came first, so the mesh itself would follow the order of the faces.
void weldIdenticalVertices(Mesh& mesh);

}  // namespace deepimage::detail
