#pragma once
// Fragment connectivity (thesis 7.4): how likely two fragments are adjacent points of one
// surface. Values near 0 connect; a pair connects below the threshold c. The thesis's function
// (eq 7.1-7.6, the "half vector") and the alternatives its Fig 7.22 compares, by name.
#include <glm/glm.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace deepimage::sampling {

enum class ConnectMethod {
  HalfVector,   // "half-vector": eq 7.6 with eq 7.4 and 7.5 (the thesis's own)
  Depth,        // "depth": eq 7.4 alone
  Normal,       // "normal": the basic normal difference of eq 7.15 alone
  DepthNormal,  // "depth-normal": eq 7.6 with 7.15 in place of 7.5
  Mark97,       // "mark97": Mark, McMillan and Bishop 1997, eq 7.16
  Frey13,       // "frey13": Frey, Sadlo and Ertl 2013, eq 7.17
};

struct ConnectParams {
  ConnectMethod method = ConnectMethod::HalfVector;
  float k = 0.3f;  // eq 7.6: the weight of the angular term against the spatial one
  float c = 0.2f;  // the threshold: connect when connect(F, G) < c
  // Lengths are measured in units of this many pixels (the capture's pixel footprint at the
  // pair's depth): 256 makes a 512-pixel capture two units wide, as normalised device
  // coordinates. The thesis gives c only "relative to pixel size"; with one-pixel units no
  // silhouette could connect (a rim is several pixels thick), against its Fig 7.21.
  float unitPixels = 256.0f;
};

// The thesis's settings for a method: c = 0.2, lowered to 0.1 for depth, normal, mark97 and
// frey13 ("for a better result and to give a fair comparison", section 7.7).
ConnectParams connectParamsFor(ConnectMethod method);

// "half-vector", "depth", "normal", "depth-normal", "mark97", "frey13".
std::string_view connectMethodName(ConnectMethod method);
// Throws Error naming the known methods for anything else.
ConnectMethod parseConnectMethod(std::string_view name);
const std::vector<ConnectMethod>& allConnectMethods();

// One end of a candidate connection: eye-space position and unit normal (z > 0 faces the
// camera, which looks down -z).
struct ConnectEnd {
  glm::vec3 position;
  glm::vec3 normal;
};

// connect(F, G) with L = G.p - F.p already divided by the length unit (unitPixels pixel
// footprints): symmetric in F and G, >= 0.
float connectValue(ConnectMethod method, float k, const ConnectEnd& f, const ConnectEnd& g,
                   float unitLength);

}  // namespace deepimage::sampling
