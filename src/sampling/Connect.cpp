#include "sampling/Connect.h"

#include "deepimage/Error.h"

namespace deepimage::sampling {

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

}  // namespace deepimage::sampling
