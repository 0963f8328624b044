#include "sampling/Connect.h"

#include <cmath>

#include "deepimage/Error.h"

namespace deepimage::sampling {
namespace {

// eq 7.16 and 7.17 divide by n_z, which vanishes at silhouettes (why the thesis finds them
// unstable there); keep the sign and bound the quotient.
float safeNz(float nz) {
  constexpr float kMin = 1e-3f;
  return std::abs(nz) < kMin ? (nz < 0.0f ? -kMin : kMin) : nz;
}

// eq 7.5 with 7.2 and 7.3: 2 - H . normalize(H_perp) = 2 - |H_perp|.
float halfVectorAngular(glm::vec3 l, glm::vec3 fn, glm::vec3 gn) {
  const glm::vec3 h = fn + gn;
  const float ll = glm::dot(l, l);
  const glm::vec3 hPerp = ll > 0.0f ? h - (glm::dot(h, l) / ll) * l : h;
  return 2.0f - glm::length(hPerp);
}

float basicNormal(glm::vec3 fn, glm::vec3 gn) {  // eq 7.15
  return 1.0f - std::max(0.0f, glm::dot(fn, gn));
}

}  // namespace

ConnectParams connectParamsFor(ConnectMethod method) {
  ConnectParams p;
  p.method = method;
  if (method != ConnectMethod::HalfVector && method != ConnectMethod::DepthNormal) p.c = 0.1f;
  return p;
}

std::string_view connectMethodName(ConnectMethod method) {
  switch (method) {
    case ConnectMethod::HalfVector: return "half-vector";
    case ConnectMethod::Depth: return "depth";
    case ConnectMethod::Normal: return "normal";
    case ConnectMethod::DepthNormal: return "depth-normal";
    case ConnectMethod::Mark97: return "mark97";
    case ConnectMethod::Frey13: return "frey13";
  }
  return "?";
}

const std::vector<ConnectMethod>& allConnectMethods() {
  static const std::vector<ConnectMethod> all{ConnectMethod::HalfVector, ConnectMethod::Depth,
                                              ConnectMethod::Normal,     ConnectMethod::DepthNormal,
                                              ConnectMethod::Mark97,     ConnectMethod::Frey13};
  return all;
}

ConnectMethod parseConnectMethod(std::string_view name) {
  std::string known;
  for (ConnectMethod m : allConnectMethods()) {
    if (connectMethodName(m) == name) return m;
    known += (known.empty() ? "" : ", ") + std::string(connectMethodName(m));
  }
  throw Error("unknown connect function '" + std::string(name) + "' (known: " + known + ")");
}

float connectValue(ConnectMethod method, float k, const ConnectEnd& f, const ConnectEnd& g,
                   float unitLength) {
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
