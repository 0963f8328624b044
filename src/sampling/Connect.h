#pragma once
// Fragment connectivity (thesis 7.4): how likely two fragments are adjacent points of one
// surface. Values near 0 connect; a pair connects below the threshold c. The thesis's function
// (eq 7.1-7.6, the "half vector") and the alternatives its Fig 7.22 compares, by name.
#include <algorithm>
#include <cmath>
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
// footprints): symmetric in F and G, >= 0. Inline (below): the 2x2 sweep calls it several
// times per fragment, about a fifth of a deep mipmap's build.
namespace connect_detail {

// eq 7.16 and 7.17 divide by n_z, which vanishes at silhouettes (why the thesis finds them
// unstable there); keep the sign and bound the quotient.
inline float safeNz(float nz) {
  constexpr float kMin = 1e-3f;
  return std::abs(nz) < kMin ? (nz < 0.0f ? -kMin : kMin) : nz;
}

// eq 7.5 with 7.2 and 7.3: 2 - H . normalize(H_perp) = 2 - |H_perp|.
inline float halfVectorAngular(glm::vec3 l, glm::vec3 fn, glm::vec3 gn) {
  const glm::vec3 h = fn + gn;
  const float ll = glm::dot(l, l);
  const glm::vec3 hPerp = ll > 0.0f ? h - (glm::dot(h, l) / ll) * l : h;
  return 2.0f - glm::length(hPerp);
}

inline float basicNormal(glm::vec3 fn, glm::vec3 gn) {  // eq 7.15
  return 1.0f - std::max(0.0f, glm::dot(fn, gn));
}

}  // namespace connect_detail

inline float connectValue(ConnectMethod method, float k, const ConnectEnd& f, const ConnectEnd& g,
                          float unitLength) {
  using namespace connect_detail;
  const glm::vec3 l = (g.position - f.position) / unitLength;  // eq 7.1
  const float dp = std::abs(l.z);                              // eq 7.4
  switch (method) {
    case ConnectMethod::HalfVector:
      return (1.0f - k) * dp + k * halfVectorAngular(l, f.normal, g.normal);  // eq 7.6
    case ConnectMethod::Depth: return dp;
    case ConnectMethod::Normal: return basicNormal(f.normal, g.normal);
    case ConnectMethod::DepthNormal: return (1.0f - k) * dp + k * basicNormal(f.normal, g.normal);
    case ConnectMethod::Mark97: {
      // Each end's tangent plane predicts half the depth change across L; what remains of the
      // actual change is the error (zero for coplanar ends).
      const glm::vec2 lxy(l.x, l.y);
      return std::abs(glm::dot(glm::vec2(f.normal), lxy) / (2.0f * safeNz(f.normal.z)) +
                      glm::dot(glm::vec2(g.normal), lxy) / (2.0f * safeNz(g.normal.z)) + l.z);
    }
    case ConnectMethod::Frey13:
      return std::abs(glm::dot(l, f.normal) / (2.0f * safeNz(f.normal.z))) +
             std::abs(glm::dot(l, g.normal) / (2.0f * safeNz(g.normal.z)));
  }
  return 0.0f;
}

}  // namespace deepimage::sampling
